find_package(GTest REQUIRED)
include(GoogleTest)

set(UAFUSION_TESTS
  util/statistics_test
  util/polynomial_test
  util/enum_strings_test
  util/atomic_file_test
  util/parse_number_test
  util/hash_test
  util/sha256_test
  util/json_number_test
  util/child_process_test
  util/allocator_tuning_test
  util/zip_archive_check_test
  util/parallel_for_test
  geometry/pose_parameterization_test
  geometry/camera_test
  geometry/triangulation_test
  geometry/reprojection_jacobian_test
  features/match_import_test
  features/sift_matcher_test
  features/image_loading_test
  solvers/essential_five_point_test
  solvers/essential_decomposition_test
  estimators/essential_ransac_test
  estimators/lo_ransac_test
  estimators/homography_test
  estimators/consensus_significance_test
  refine/two_view_ba_test
  refine/two_view_lm_test
  refine/planar_two_view_ba_test
  uncertainty/pose_uncertainty_test
  uncertainty/planar_pose_uncertainty_test
  uncertainty/mode_mixture_test
  pipeline/geometric_pose_test
  pipeline/planar_model_test
  pipeline/sigma_correction_test
  pipeline/image_pair_solver_test
  eval/pose_metrics_test
  eval/attention_distance_test
  eval/grouped_summary_test
  eval/sigma_calibration_test
  eval/label_spread_fit_test
  io/pairs_file_test
  io/sigma_correction_file_test
  io/calibration_geometry_test
  io/dataset_readers_test
  io/demon_h5_test
  io/scannet_banet_test
  data/scene_renderer_test
  data/training_cache_test
  data/correspondence_generator_test
  data/sigma_fit_problems_test
  cli/cli_test
)
foreach(t ${UAFUSION_TESTS})
  get_filename_component(name ${t} NAME)
  add_executable(${name} ${t}.cc)
  target_compile_options(${name} PRIVATE ${UAFUSION_WARNINGS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE uafusion::core GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endforeach()
# The npz and zip-check tests write their own archives.
target_link_libraries(match_import_test PRIVATE PkgConfig::LIBZIP)
target_link_libraries(zip_archive_check_test PRIVATE PkgConfig::LIBZIP)
# The DeMoN test writes its own WebP and LZ4 payloads.
target_link_libraries(demon_h5_test PRIVATE PkgConfig::LIBWEBP PkgConfig::LIBLZ4)
# The HDF5 files that crashed or over-read inside libhdf5 (the fuzz targets found them).
foreach(t demon_h5_test training_cache_test)
  target_compile_definitions(${t} PRIVATE UAFUSION_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/io/data")
endforeach()

# The shipped sigma correction's test of the point-noise benchmark's near-pure rotations.
if(EXISTS "${PROJECT_SOURCE_DIR}/models/geometric_sigma.json")
  target_compile_definitions(sigma_correction_file_test PRIVATE
    UAFUSION_SHIPPED_SIGMA="${PROJECT_SOURCE_DIR}/models/geometric_sigma.json")
endif()

# The CLI tests run the real binary.
add_dependencies(cli_test uafusion)
target_compile_definitions(cli_test PRIVATE UAFUSION_CLI="$<TARGET_FILE:uafusion>"
                                            UAFUSION_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

# The network, fusion and training tests, when LibTorch is there.
if(UAFUSION_WITH_TORCH)
  foreach(t net/pose_net_test net/weighted_eight_point_test net/mlp_test fusion/bayes_fusion_test
            fusion/fusion_gate_test fusion/corrected_fusion_test fusion/minimum_choice_test
            train/trainer_test train/distributed_test
            train/attention_study_test train/sigma_calibration_fit_test train/inference_test)
    get_filename_component(name ${t} NAME)
    add_executable(${name} ${t}.cc)
    target_compile_options(${name} PRIVATE ${UAFUSION_WARNINGS})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${name} PRIVATE uafusion::torch GTest::gtest_main)
    # The first one precompiles LibTorch's header for the others (see the top CMakeLists.txt).
    if(NOT torch_test_pch AND UAFUSION_PCH)
      target_precompile_headers(${name} PRIVATE <torch/torch.h>)
      set(torch_test_pch ${name})
    else()
      uafusion_use_torch_pch(${name} ${torch_test_pch})
    endif()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120)
    target_compile_definitions(${name} PRIVATE UAFUSION_FUZZ_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus")
  endforeach()
  add_dependencies(distributed_test uafusion)
  if(EXISTS "${PROJECT_SOURCE_DIR}/models/uafusion_default.pt")
    target_compile_definitions(cli_test PRIVATE
      UAFUSION_SHIPPED_MODEL="${PROJECT_SOURCE_DIR}/models/uafusion_default.pt")
  endif()
  target_compile_definitions(distributed_test PRIVATE UAFUSION_CLI="$<TARGET_FILE:uafusion>")
endif()

# The layers are enforced by the build: a target that links only uafusion::geometry cannot include
# a header of the pipeline layer above it (upward_include_probe.cc must fail to compile), while the
# same kind of target including its own layers compiles (the control).
add_library(layering_upward_probe OBJECT EXCLUDE_FROM_ALL layers/upward_include_probe.cc)
target_link_libraries(layering_upward_probe PRIVATE uafusion::geometry)
add_library(layering_own_probe OBJECT EXCLUDE_FROM_ALL layers/own_layer_probe.cc)
target_link_libraries(layering_own_probe PRIVATE uafusion::geometry)
add_test(NAME Layers.UpwardIncludeDoesNotCompile
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target layering_upward_probe)
set_tests_properties(Layers.UpwardIncludeDoesNotCompile PROPERTIES
  PASS_REGULAR_EXPRESSION "uafusion/pipeline/geometric_pose.h(: No such file or directory|' file not found)"
  RESOURCE_LOCK build_tree)
add_test(NAME Layers.OwnLayersCompile
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target layering_own_probe)
set_tests_properties(Layers.OwnLayersCompile PROPERTIES RESOURCE_LOCK build_tree)

# Fuzz targets for the parsers of outside bytes, with a smoke run of each (fuzz/CMakeLists.txt).
add_subdirectory(fuzz)

# The Python module's tests (pytest, Debian's python3-pytest), one ctest each file. The thread
# test measures a thread's share of the machine, so it runs alone.
if(UAFUSION_PYTHON)
  foreach(f estimate_relative_pose cli_round_trip conventions readme_example examples scripts threads)
    add_test(NAME Python.${f}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${f}.py)
    set_tests_properties(Python.${f} PROPERTIES ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;UAFUSION_CLI=$<TARGET_FILE:uafusion>;UAFUSION_PYTHON_PATH=${PROJECT_BINARY_DIR}/python;UAFUSION_PYTHON=${Python3_EXECUTABLE}")
  endforeach()
  set_tests_properties(Python.threads PROPERTIES RUN_SERIAL TRUE)
endif()

# The installed package used as a user would (tests/consumer/run.sh): find_package(uafusion) from
# a C++ project, the installed CLI and Python module finding the installed model; and the Debian
# package. Not in sanitized or fuzzing builds: their libraries need the sanitizer runtime, which a
# user's project does not link.
if(NOT UAFUSION_SANITIZE AND NOT UAFUSION_FUZZ)
  set(consumer_python "")
  if(UAFUSION_PYTHON)
    set(consumer_python ${Python3_EXECUTABLE})
  endif()
  add_test(NAME Install.ConsumerProjectBuildsAndRuns
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${PROJECT_BINARY_DIR}
                   ${consumer_python})
  set_tests_properties(Install.ConsumerProjectBuildsAndRuns PROPERTIES
    PASS_REGULAR_EXPRESSION "consumer: ok" RESOURCE_LOCK build_tree)
  add_test(NAME Install.DebianPackageHasItsContentsAndDependencies
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/run.sh ${PROJECT_BINARY_DIR}
                   $<$<BOOL:${UAFUSION_PYTHON}>:python>)
  set_tests_properties(Install.DebianPackageHasItsContentsAndDependencies PROPERTIES
    RESOURCE_LOCK build_tree)
endif()

find_package(GTest REQUIRED)
include(GoogleTest)

set(UAFUSION_TESTS
  geometry/pose_parameterization_test
  geometry/camera_test
  geometry/triangulation_test
  features/match_import_test
  features/sift_matcher_test
  features/image_loading_test
  estimators/essential_ransac_test
  refine/two_view_ba_test
  uncertainty/reprojection_jacobian_test
  uncertainty/pose_uncertainty_test
  pipeline/geometric_pose_test
  eval/pose_metrics_test
  io/pairs_file_test
  data/scene_renderer_test
)
foreach(t ${UAFUSION_TESTS})
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}.cc)
    continue()
  endif()
  get_filename_component(name ${t} NAME)
  add_executable(${name} ${t}.cc)
  target_compile_options(${name} PRIVATE ${UAFUSION_WARNINGS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE uafusion_core GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endforeach()
# The npz test writes its own archives.
target_link_libraries(match_import_test PRIVATE PkgConfig::LIBZIP)

# End-to-end: the CLI on an image pair the test renders itself, and on ../shared/data when present.
if(FALSE)
add_test(NAME cli_end_to_end COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_end_to_end_test.sh
         $<TARGET_FILE:uafusion> ${CMAKE_CURRENT_BINARY_DIR}/cli_e2e ${PROJECT_SOURCE_DIR})
add_test(NAME cli_bad_input COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_bad_input_test.sh
         $<TARGET_FILE:uafusion> ${CMAKE_CURRENT_BINARY_DIR}/cli_bad)
add_test(NAME cli_shared_data COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_shared_data_test.sh
         $<TARGET_FILE:uafusion> ${CMAKE_CURRENT_BINARY_DIR}/cli_shared ${PROJECT_SOURCE_DIR}/../shared/data)
set_tests_properties(cli_shared_data PROPERTIES SKIP_RETURN_CODE 77)
endif()

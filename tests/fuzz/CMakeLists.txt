# Fuzz targets for every parser of outside bytes, each a libFuzzer LLVMFuzzerTestOneInput with a
# seed corpus in corpus/<target>/.
#   - The default build (GCC) links each with standalone_main.cc, a seeded mutation driver, and
#     ctest runs a smoke run of every target (a few thousand executions).
#   - UAFUSION_FUZZ=ON (clang, scripts/fuzz.sh) links them with libFuzzer for coverage-guided runs.
set(UAFUSION_FUZZ_CORE npy npz_matches match_text pairs_file tum kitti colmap scannet_banet
                       demon_h5 training_cache sigma_correction image_file)
set(UAFUSION_FUZZ_TORCH net_config model)
set(UAFUSION_FUZZ_SMOKE_RUNS 3000 CACHE STRING "Executions of each fuzz target's ctest smoke run")

set(targets ${UAFUSION_FUZZ_CORE})
if(UAFUSION_WITH_TORCH)
  list(APPEND targets ${UAFUSION_FUZZ_TORCH})
endif()
foreach(t ${targets})
  set(exe fuzz_${t})
  add_executable(${exe} ${t}_fuzz.cc)
  target_compile_options(${exe} PRIVATE ${UAFUSION_WARNINGS})
  target_include_directories(${exe} PRIVATE ${PROJECT_SOURCE_DIR})
  if(t IN_LIST UAFUSION_FUZZ_TORCH)
    target_link_libraries(${exe} PRIVATE uafusion::torch)
  else()
    target_link_libraries(${exe} PRIVATE uafusion::core)
  endif()
  if(UAFUSION_FUZZ)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(${exe} PRIVATE standalone_main.cc)
  endif()
  if(UAFUSION_FUZZ)
    continue()  # libFuzzer writes new inputs into its corpus folder: scripts/fuzz.sh runs these
  endif()
  set(runs ${UAFUSION_FUZZ_SMOKE_RUNS})
  if(t STREQUAL model)
    set(runs 300)  # a load builds a network: milliseconds each
  endif()
  add_test(NAME Fuzz.${t}
           COMMAND ${exe} -runs=${runs} -seed=1 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()

# The core's benchmarks with a command line.
foreach(b accuracy_bench anchor_bench few_inlier_bench sift_memory_bench)
  add_executable(${b} ${b}.cc)
  target_compile_options(${b} PRIVATE ${UAFUSION_WARNINGS})
  target_link_libraries(${b} PRIVATE uafusion::core CLI11::CLI11)
endforeach()

# Linux's page mapping, no library of the project's.
add_executable(page_touch_bench page_touch_bench.cc)
target_compile_options(page_touch_bench PRIVATE ${UAFUSION_WARNINGS})
target_link_libraries(page_touch_bench PRIVATE fmt::fmt)

find_package(benchmark REQUIRED)
add_executable(speed_bench speed_bench.cc)
target_compile_options(speed_bench PRIVATE ${UAFUSION_WARNINGS})
target_link_libraries(speed_bench PRIVATE uafusion::core benchmark::benchmark)

if(UAFUSION_WITH_TORCH)
  add_executable(net_bench net_bench.cc)
  target_compile_options(net_bench PRIVATE ${UAFUSION_WARNINGS})
  target_link_libraries(net_bench PRIVATE uafusion::torch benchmark::benchmark)
  add_executable(eight_point_bench eight_point_bench.cc)
  target_compile_options(eight_point_bench PRIVATE ${UAFUSION_WARNINGS})
  target_link_libraries(eight_point_bench PRIVATE uafusion::torch CLI11::CLI11)
endif()

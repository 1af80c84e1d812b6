add_executable(accuracy_bench accuracy_bench.cc)
target_compile_options(accuracy_bench PRIVATE ${UAFUSION_WARNINGS})
target_link_libraries(accuracy_bench PRIVATE uafusion::core CLI11::CLI11)

find_package(benchmark REQUIRED)
add_executable(speed_bench speed_bench.cc)
target_compile_options(speed_bench PRIVATE ${UAFUSION_WARNINGS})
target_link_libraries(speed_bench PRIVATE uafusion::core benchmark::benchmark)

if(UAFUSION_WITH_TORCH)
  add_executable(net_bench net_bench.cc)
  target_compile_options(net_bench PRIVATE ${UAFUSION_WARNINGS})
  target_link_libraries(net_bench PRIVATE uafusion::torch benchmark::benchmark)
endif()

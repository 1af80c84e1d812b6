cmake_minimum_required(VERSION 3.18)
project(uafusion VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(UAFUSION_WITH_TORCH "Build the network, fusion and training (LibTorch)" ON)
option(UAFUSION_BUILD_TESTS "Build the GoogleTest suite" ON)
option(UAFUSION_BUILD_BENCH "Build the benchmarks" ON)
option(UAFUSION_FUZZ "Link the fuzz targets with libFuzzer (clang; scripts/fuzz.sh)" OFF)
set(UAFUSION_SANITIZE "" CACHE STRING
    "Sanitizers for every target, e.g. address,undefined,float-cast-overflow (scripts/sanitize.sh)")

if(UAFUSION_SANITIZE)
  # float-cast-overflow is not in GCC's "undefined" group: name it. A finding stops the test.
  # GCC 12 reports false maybe-uninitialized warnings inside libstdc++'s <regex> once sanitized.
  add_compile_options(-fsanitize=${UAFUSION_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all
                      $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  add_link_options(-fsanitize=${UAFUSION_SANITIZE})
endif()

if(UAFUSION_FUZZ)
  # Coverage instrumentation for everything the targets reach; the targets add -fsanitize=fuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)
find_package(Ceres 2.1 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(ZLIB REQUIRED)  # zlib1g-dev: CRC-32 of PNG chunks (features/image_file_check)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # libssl-dev: SHA-256 of model files
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)
pkg_check_modules(LIBWEBP REQUIRED IMPORTED_TARGET libwebp)
pkg_check_modules(LIBLZ4 REQUIRED IMPORTED_TARGET liblz4)

if(UAFUSION_WITH_TORCH)
  find_package(Torch QUIET)
  if(NOT Torch_FOUND)
    # libtorch-dev is optional: without it the geometric core, its CLI commands and tests build.
    message(STATUS "LibTorch not found: building the geometric core only")
    set(UAFUSION_WITH_TORCH OFF)
  endif()
endif()

set(UAFUSION_WARNINGS -Wall -Wextra)
include(cmake/UafusionLayers.cmake)

# The geometric core, bottom to top. Each layer links only the layers below it (see
# cmake/UafusionLayers.cmake: an upward #include does not compile):
#   util -> geometry -> features -> estimators, refine, uncertainty -> pipeline
#        -> eval -> io -> data
uafusion_add_layer(util PUBLIC_LIBS Eigen3::Eigen nlohmann_json::nlohmann_json
                   PRIVATE_LIBS OpenSSL::Crypto)
uafusion_add_layer(geometry DEPS util)
uafusion_add_layer(features DEPS geometry PUBLIC_LIBS ${OpenCV_LIBS}
                   PRIVATE_LIBS PkgConfig::LIBZIP ZLIB::ZLIB)
uafusion_add_layer(estimators DEPS features)
uafusion_add_layer(refine DEPS features PUBLIC_LIBS Ceres::ceres)
uafusion_add_layer(uncertainty DEPS features)
uafusion_add_layer(pipeline DEPS estimators refine uncertainty)
uafusion_add_layer(eval DEPS geometry PUBLIC_LIBS nlohmann_json::nlohmann_json PRIVATE_LIBS fmt::fmt)
uafusion_add_layer(io DEPS pipeline eval PUBLIC_LIBS nlohmann_json::nlohmann_json PkgConfig::HDF5
                   PRIVATE_LIBS fmt::fmt PkgConfig::LIBWEBP PkgConfig::LIBLZ4)
uafusion_add_layer(data DEPS io PRIVATE_LIBS fmt::fmt)
uafusion_add_group(core util geometry features estimators refine uncertainty pipeline eval io data)

add_executable(uafusion
  src/cli/main.cc
  src/cli/geometric_command.cc
  src/cli/pose_command.cc
  src/cli/analyze_command.cc
  src/cli/eval_command.cc
  src/cli/synth_command.cc
  src/cli/prepare_command.cc
  src/cli/gencorr_command.cc
  src/cli/fit_sigma_command.cc
  src/cli/shipped_files.cc
  src/cli/cache_build_flags.cc
  src/cli/progress_bar.cc
  src/cli/pipeline_flags.cc
  src/cli/network_flags.cc
  src/cli/gnuplot.cc
  src/cli/attention_figure.cc
  src/cli/labelled_pairs.cc
)
target_compile_options(uafusion PRIVATE ${UAFUSION_WARNINGS})
target_link_libraries(uafusion PRIVATE uafusion::core CLI11::CLI11 fmt::fmt)

# The network, fusion and training: LibTorch lives here and only here.
#   net, fusion -> train (which also links the core's data and eval)
if(UAFUSION_WITH_TORCH)
  find_package(Gloo REQUIRED)  # libgloo-dev: the headers ProcessGroupGloo.hpp includes
  uafusion_add_layer(net DEPS eval fusion PUBLIC_LIBS ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json)
  uafusion_add_layer(fusion DEPS geometry PUBLIC_LIBS ${TORCH_LIBRARIES})
  uafusion_add_layer(train DEPS net fusion data PRIVATE_LIBS gloo fmt::fmt)
  target_compile_definitions(uafusion_train PRIVATE USE_C10D_GLOO)
  uafusion_add_group(torch fusion net train)
  target_compile_definitions(uafusion_torch INTERFACE UAFUSION_WITH_TORCH=1)
  target_sources(uafusion PRIVATE src/cli/train_command.cc src/cli/calibrate_command.cc
                                  src/cli/model_command.cc)
  target_link_libraries(uafusion PRIVATE uafusion::torch)
endif()

if(UAFUSION_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(UAFUSION_BUILD_BENCH)
  add_subdirectory(bench)
endif()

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
option(UAFUSION_PYTHON "Build the Python module (pybind11-dev, python3-dev, python3-numpy)" ON)
option(UAFUSION_PCH "Parse LibTorch's header once per build (a precompiled <torch/torch.h>)" ON)
option(UAFUSION_FUZZ "Link the fuzz targets with libFuzzer (clang; scripts/fuzz.sh)" OFF)
set(UAFUSION_SANITIZE "" CACHE STRING
    "Sanitizers for every target, e.g. address,undefined,float-cast-overflow (scripts/sanitize.sh)")

if(UAFUSION_PYTHON)
  # The static layers are linked into the Python module, a shared object.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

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
# libturbojpeg0-dev: the JPEG entropy-data check before decoding (features/image_file_check)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)

if(UAFUSION_WITH_TORCH)
  find_package(Torch QUIET)
  if(NOT Torch_FOUND)
    # libtorch-dev is optional: without it the geometric core, its CLI commands and tests build.
    message(STATUS "LibTorch not found: building the geometric core only")
    set(UAFUSION_WITH_TORCH OFF)
  endif()
endif()

set(UAFUSION_WARNINGS -Wall -Wextra)
include(GNUInstallDirs)
include(cmake/UafusionLayers.cmake)

# The geometric core, bottom to top. Each layer links only the layers below it (see
# cmake/UafusionLayers.cmake: an upward #include does not compile):
#   util -> geometry -> features, solvers -> estimators, refine, uncertainty -> pipeline
#        -> eval -> io -> data
uafusion_add_layer(util PUBLIC_LIBS Eigen3::Eigen nlohmann_json::nlohmann_json
                   PRIVATE_LIBS OpenSSL::Crypto PkgConfig::LIBZIP)
uafusion_add_layer(geometry DEPS util)
uafusion_add_layer(features DEPS geometry PUBLIC_LIBS ${OpenCV_LIBS}
                   PRIVATE_LIBS PkgConfig::LIBZIP ZLIB::ZLIB PkgConfig::TURBOJPEG)
uafusion_add_layer(solvers DEPS geometry)
uafusion_add_layer(estimators DEPS features solvers)
uafusion_add_layer(refine DEPS features PUBLIC_LIBS Ceres::ceres)
uafusion_add_layer(uncertainty DEPS features)
uafusion_add_layer(pipeline DEPS estimators refine uncertainty PRIVATE_LIBS fmt::fmt)
uafusion_add_layer(eval DEPS geometry PUBLIC_LIBS nlohmann_json::nlohmann_json PRIVATE_LIBS fmt::fmt)
uafusion_add_layer(io DEPS pipeline eval PUBLIC_LIBS nlohmann_json::nlohmann_json PkgConfig::HDF5
                   PRIVATE_LIBS fmt::fmt PkgConfig::LIBWEBP PkgConfig::LIBLZ4)
uafusion_add_layer(data DEPS io PRIVATE_LIBS fmt::fmt)
uafusion_add_group(core util geometry features solvers estimators refine uncertainty pipeline eval io data)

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
  uafusion_add_layer(fusion DEPS geometry uncertainty PUBLIC_LIBS ${TORCH_LIBRARIES})
  uafusion_add_layer(train DEPS net fusion data PRIVATE_LIBS gloo fmt::fmt)
  target_compile_definitions(uafusion_train PRIVATE USE_C10D_GLOO)
  uafusion_add_group(torch fusion net train)
  # <torch/torch.h> alone takes about 20 s of a 25 s compile: precompiled once for the libraries
  # (-fPIC), once for the CLI and once for the other executables (-fPIE; GCC takes a precompiled
  # header only where every macro it was made with is defined alike), and reused by every target
  # that includes it: about a quarter less compile time where LibTorch is included.
  if(UAFUSION_PCH)
    target_precompile_headers(uafusion_fusion PRIVATE <torch/torch.h>)
    target_precompile_headers(uafusion PRIVATE <torch/torch.h>)
    # The CLI's sources that never include LibTorch: loading the 500 MB header costs them more
    # than it saves.
    set(torch_cli_sources eval_command pose_command network_flags attention_figure train_command
                          calibrate_command model_command)
    get_target_property(cli_sources uafusion SOURCES)
    foreach(f IN LISTS cli_sources)
      get_filename_component(stem ${f} NAME_WE)
      if(NOT stem IN_LIST torch_cli_sources)
        set_source_files_properties(${f} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
      endif()
    endforeach()
  endif()
  # uafusion_use_torch_pch(TARGET [DONOR]): TARGET reuses the precompiled header of DONOR, by
  # default the libraries'. A donor of its own kind is made with target_precompile_headers.
  function(uafusion_use_torch_pch target)
    set(donor uafusion_fusion)
    if(ARGC GREATER 1)
      set(donor ${ARGV1})
    endif()
    if(UAFUSION_PCH AND TARGET ${donor})
      target_precompile_headers(${target} REUSE_FROM ${donor})
    endif()
  endfunction()
  uafusion_use_torch_pch(uafusion_net)
  uafusion_use_torch_pch(uafusion_train)
  target_compile_definitions(uafusion_torch INTERFACE UAFUSION_WITH_TORCH=1)
  target_sources(uafusion PRIVATE src/cli/train_command.cc src/cli/calibrate_command.cc
                                  src/cli/model_command.cc)
  target_link_libraries(uafusion PRIVATE uafusion::torch)
endif()

# The Python module, for the system Python: a pyenv or venv first on PATH has neither Debian's
# numpy nor its pybind11 (-DPython3_EXECUTABLE=... builds for another).
if(UAFUSION_PYTHON)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
  find_package(pybind11 CONFIG QUIET)
  if(Python3_FOUND AND pybind11_FOUND)
    add_subdirectory(src/python)
  else()
    message(STATUS "Python 3 with numpy, or pybind11, not found: no Python module")
    set(UAFUSION_PYTHON OFF)
  endif()
endif()

include(cmake/UafusionInstall.cmake)

if(UAFUSION_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(UAFUSION_BUILD_BENCH)
  add_subdirectory(bench)
endif()

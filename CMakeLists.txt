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

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)
find_package(Ceres 2.1 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)
pkg_check_modules(LIBWEBP REQUIRED IMPORTED_TARGET libwebp)
pkg_check_modules(LIBLZ4 REQUIRED IMPORTED_TARGET liblz4)

if(UAFUSION_WITH_TORCH)
  find_package(Torch QUIET)
  if(NOT Torch_FOUND)
    # The network arrives with a later issue; the geometric core never needs it.
    message(STATUS "LibTorch not found: building the geometric core only")
    set(UAFUSION_WITH_TORCH OFF)
  endif()
endif()

set(UAFUSION_WARNINGS -Wall -Wextra)

# The geometric core: geometry -> features -> estimators -> refine/uncertainty -> pipeline
# -> data/eval/io. No LibTorch here.
add_library(uafusion_core
  src/uafusion/geometry/pose_parameterization.cc
  src/uafusion/geometry/camera.cc
  src/uafusion/geometry/triangulation.cc
  src/uafusion/features/correspondences.cc
  src/uafusion/features/sift_matcher.cc
  src/uafusion/features/npz_reader.cc
  src/uafusion/features/match_import.cc
  src/uafusion/features/image_loading.cc
  src/uafusion/estimators/essential_ransac.cc
  src/uafusion/refine/two_view_ba.cc
  src/uafusion/uncertainty/reprojection_jacobian.cc
  src/uafusion/uncertainty/pose_uncertainty.cc
  src/uafusion/pipeline/geometric_pose.cc
  src/uafusion/pipeline/image_pair_solver.cc
  src/uafusion/data/synthetic_two_view.cc
  src/uafusion/data/scene_renderer.cc
  src/uafusion/data/procedural_texture.cc
  src/uafusion/data/image_texture.cc
  src/uafusion/data/scene_presets.cc
  src/uafusion/data/training_cache.cc
  src/uafusion/data/prepare_cache.cc
  src/uafusion/eval/pose_metrics.cc
  src/uafusion/eval/grouped_summary.cc
  src/uafusion/eval/attention_distance.cc
  src/uafusion/io/pairs_file.cc
  src/uafusion/io/result_json.cc
  src/uafusion/io/dataset_readers.cc
  src/uafusion/io/hdf5_file.cc
  src/uafusion/io/demon_h5.cc
  src/uafusion/io/scannet_banet.cc
  src/uafusion/io/pair_images.cc
)
target_include_directories(uafusion_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(uafusion_core PRIVATE ${UAFUSION_WARNINGS})
target_link_libraries(uafusion_core PUBLIC Eigen3::Eigen ${OpenCV_LIBS} Ceres::ceres
  nlohmann_json::nlohmann_json PkgConfig::HDF5 PRIVATE fmt::fmt PkgConfig::LIBZIP PkgConfig::LIBWEBP
  PkgConfig::LIBLZ4)

add_executable(uafusion
  src/cli/main.cc
  src/cli/geometric_command.cc
  src/cli/pose_command.cc
  src/cli/analyze_command.cc
  src/cli/eval_command.cc
  src/cli/synth_command.cc
  src/cli/prepare_command.cc
  src/cli/progress_bar.cc
  src/cli/pipeline_flags.cc
  src/cli/network_flags.cc
  src/cli/gnuplot.cc
  src/cli/attention_figure.cc
)
target_compile_options(uafusion PRIVATE ${UAFUSION_WARNINGS})
target_link_libraries(uafusion PRIVATE uafusion_core CLI11::CLI11 fmt::fmt)

# The network, fusion and training: LibTorch lives here and only here.
if(UAFUSION_WITH_TORCH)
  add_library(uafusion_torch
    src/uafusion/net/net_config.cc
    src/uafusion/net/resnet.cc
    src/uafusion/net/point_encoders.cc
    src/uafusion/net/pose_net.cc
    src/uafusion/net/model_io.cc
    src/uafusion/fusion/bayes_fusion.cc
    src/uafusion/train/pose_loss.cc
    src/uafusion/train/cache_batch.cc
    src/uafusion/train/pose_step.cc
    src/uafusion/train/trainer.cc
    src/uafusion/train/distributed.cc
    src/uafusion/train/inference.cc
    src/uafusion/train/ablation.cc
    src/uafusion/train/attention_study.cc
  )
  target_compile_options(uafusion_torch PRIVATE ${UAFUSION_WARNINGS})
  find_package(Gloo REQUIRED)  # libgloo-dev: the headers ProcessGroupGloo.hpp includes
  target_link_libraries(uafusion_torch PUBLIC uafusion_core ${TORCH_LIBRARIES} PRIVATE gloo fmt::fmt)
  target_compile_definitions(uafusion_torch PUBLIC UAFUSION_WITH_TORCH=1 PRIVATE USE_C10D_GLOO)
  target_sources(uafusion PRIVATE src/cli/train_command.cc)
  target_link_libraries(uafusion PRIVATE uafusion_torch)
endif()

if(UAFUSION_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(UAFUSION_BUILD_BENCH)
  add_subdirectory(bench)
endif()

// Command-line flags for the geometric pipeline, shared by the subcommands.
#pragma once

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "uafusion/eval/sigma_calibration.h"
#include "uafusion/pipeline/image_pair_solver.h"

namespace uafusion::cli {

struct PipelineFlags {
  std::string ransac = "lo-ransac";
  std::string loss = "none";
  std::string ba_solver = "schur_lm";
  bool no_reselect = false;
  bool no_planar_model = false;
  bool unscaled = false;
  std::string sigma_correction = "auto";  // a file, none, or auto (the shipped one if found)
};

// --solver-threads' default: the machine's cores, at most 4.
int DefaultSolverThreads();

// The shipped sigma correction: $UAFUSION_SIGMA_CORRECTION, else models/geometric_sigma.json
// beside or above the executable's folder.
std::string DefaultSigmaCorrectionPath();

// fx,fy,cx,cy; throws CommandError naming the flag.
Camera ParseCameraFlag(const std::string& text, const std::string& flag);

// The arguments `pose` and `geometric` share: two images, their intrinsics, imported matches.
struct ImagePairInput {
  std::string image0, image1, k0, k1, matches;
};
void AddImagePairArgs(CLI::App* app, ImagePairInput* input);

struct LoadedImagePair {
  cv::Mat image0, image1;
  Camera camera0, camera1;                 // camera1 is camera0 when --K1 is not given
  std::optional<Correspondences> matches;  // when --matches is given
};
// Throws CommandError on an unreadable image or match file, a bad K, or images of different
// sizes with only --K0 (one K cannot fit both).
LoadedImagePair LoadImagePair(const ImagePairInput& input, const ImagePairOptions& options);

void AddPipelineFlags(CLI::App* app, ImagePairOptions* options, PipelineFlags* flags);
// Turns the string flags into enums and loads the sigma correction; throws CLI::ValidationError on
// an unknown name and CommandError on a bad correction file. --unscaled turns the automatic
// correction off (it was fitted on the scaled sigma); an explicit one with it is an error.
void ResolvePipelineFlags(const PipelineFlags& flags, ImagePairOptions* options);
// Says on stderr what about sigma_g must not pass unnoticed: with the automatic choice and no
// shipped file, that it is the first-order one (several times too small on real pairs); with a
// correction fitted on another RANSAC's poses than `geometric` runs, that it may be off. Commands
// call it once they have a result, so that a failure still prints exactly one line.
void NoteSigmaCorrection(const PipelineFlags& flags, const GeometricPoseOptions& geometric);
// A note on stderr where the pose passed the a-contrario test but not its strict threshold
// (GeometricPoseOptions::kStrictLog10Nfa): on real pairs such poses were often wrong.
void NoteWeakConsensus(const GeometricPoseResult& g, const GeometricPoseOptions& geometric);
// A note on stderr where the model's sigma calibration was fitted on another geometric sigma
// (RANSAC or sigma correction) than this run's (io/calibration_geometry.h).
void NoteCalibrationGeometry(const std::optional<SigmaCalibration>& calibration,
                             const GeometricPoseOptions& geometric);

// One line for the human-readable outputs: which sigma correction the geometric sigma carries
// (its file and factors), or that it is the first-order sigma.
std::string DescribeGeometricSigma(const GeometricPoseResult& g);

}  // namespace uafusion::cli

#include "pipeline_flags.h"

#include "commands.h"

namespace uafusion::cli {

Camera ParseCameraFlag(const std::string& text, const std::string& flag) {
  const auto c = Camera::Parse(text);
  if (!c) throw CommandError(flag + " must be fx,fy,cx,cy (got '" + text + "')");
  if (!c->IsValid())
    throw CommandError(flag + " needs positive, finite focal lengths (got '" + text + "')");
  return *c;
}

void AddPipelineFlags(CLI::App* app, ImagePairOptions* o, PipelineFlags* f) {
  app->add_option("--max-side", o->max_side, "Resize so the longer side is at most this (0: never)")
      ->capture_default_str();
  app->add_option("--max-features", o->sift.max_features, "SIFT keypoints per image")
      ->capture_default_str();
  app->add_option("--ratio", o->sift.ratio, "Lowe ratio test threshold")->capture_default_str();
  app->add_option("--ransac", f->ransac, "ransac | lmeds | usac | magsac | usac-accurate")
      ->capture_default_str();
  app->add_option("--threshold", o->geometric.ransac.threshold_px,
                  "RANSAC inlier threshold, pixels")
      ->capture_default_str();
  app->add_option("--ba-loss", f->loss, "none | huber | cauchy | soft_l1")->capture_default_str();
  app->add_option("--ba-max-iterations", o->geometric.ba.max_iterations, "BA iteration cap")
      ->capture_default_str();
  app->add_flag("--no-reselect", f->no_reselect,
                "Keep RANSAC's inliers (no sigma-based re-selection)");
  app->add_flag(
      "--unscaled", f->unscaled,
      "Paper's Lambda = J^T J with unit pixel noise (default: scaled by the residual variance)");
}

void ResolvePipelineFlags(const PipelineFlags& f, ImagePairOptions* o) {
  const auto method = RansacMethodFromString(f.ransac);
  if (!method) throw CLI::ValidationError("--ransac", "unknown method '" + f.ransac + "'");
  o->geometric.ransac.method = *method;
  const auto loss = RobustLossFromString(f.loss);
  if (!loss) throw CLI::ValidationError("--ba-loss", "unknown loss '" + f.loss + "'");
  o->geometric.ba.loss = *loss;
  if (f.no_reselect) o->geometric.reselect_iterations = 0;
  o->geometric.uncertainty.scale_by_residual_variance = !f.unscaled;
}

}  // namespace uafusion::cli

// The network and the fusion from Python (LibTorch builds): uafusion.Model, pose() on two numpy
// images with the same record as `pose --json`, and the paper's per-parameter Bayes fusion.
#include <fmt/format.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "numpy_input.h"
#include "numpy_output.h"
#include "uafusion/features/match_import.h"
#include "uafusion/fusion/bayes_fusion.h"
#include "uafusion/io/calibration_geometry.h"
#include "uafusion/io/result_json.h"
#include "uafusion/net/model_io.h"
#include "uafusion/pipeline/network_input.h"
#include "uafusion/train/inference.h"

namespace uafusion::python {

namespace {

// A loaded model file, with where it came from.
struct Model {
  PoseNet net;
  std::string path;
};

Model LoadModelOrRaise(const std::string& path) {
  std::string err;
  auto net = LoadModel(path, &err);
  if (!net) throw py::value_error(err);
  return {*net, path};
}

py::dict ModelInfo(Model& m) {
  py::dict d;
  d["path"] = m.path;
  d["config"] = FromJson(ToJson(m.net->config()));
  d["calibrated"] = m.net->calibration().has_value();
  d["sha256"] = StoredModelDigest(m.path);
  return d;
}

// Matches given by the user: None, a file the CLI's --matches reads (.txt or SuperGlue .npz), a
// (points0, points1) pair of N x 2 arrays, or a dict with 'points0' and 'points1'.
std::optional<Correspondences> MatchesFromObject(const py::handle& obj) {
  if (obj.is_none()) return std::nullopt;
  if (py::isinstance<py::str>(obj)) {
    std::string err;
    auto c = ImportMatches(obj.cast<std::string>(), &err);
    if (!c) throw py::value_error(err);
    return c;
  }
  if (py::isinstance<py::dict>(obj)) {
    const auto d = py::reinterpret_borrow<py::dict>(obj);
    if (!d.contains("points0") || !d.contains("points1"))
      throw py::value_error("matches: a dict needs 'points0' and 'points1'");
    return CorrespondencesFromArrays(d["points0"], d["points1"],
                                     d.contains("scores") ? d["scores"] : py::none());
  }
  const auto t = obj.cast<py::sequence>();
  if (t.size() != 2) throw py::value_error("matches: give (points0, points1)");
  return CorrespondencesFromArrays(t[0], t[1], py::none());
}

nlohmann::json Pose(const py::handle& image0, const py::handle& image1, const py::handle& K0,
                    const py::handle& K1, const py::handle& matches, Model* model,
                    const py::handle& options, const std::string& shipped_correction) {
  const cv::Mat a = ImageFromArray(image0, "image0"), b = ImageFromArray(image1, "image1");
  const Camera k0 = CameraFromObject(K0, "K0");
  if (K1.is_none() && a.size() != b.size())
    throw py::value_error(
        fmt::format("the images differ in size ({}x{} and {}x{}) but only K0 was given; give K1",
                    a.cols, a.rows, b.cols, b.rows));
  const Camera k1 = K1.is_none() ? k0 : CameraFromObject(K1, "K1");
  const std::optional<Correspondences> imported = MatchesFromObject(matches);
  const ImagePairOptions o = OptionsFromDict(options, shipped_correction);
  if (model && model->net->calibration())
    if (const std::string m = CalibrationGeometryMismatch(*model->net->calibration(), o.geometric);
        !m.empty())
      WarnAtCaller(m);
  py::gil_scoped_release release;
  const ImagePairResult r = SolveImagePair(a, b, k0, k1, o, imported ? &*imported : nullptr);
  if (!model) {
    if (!r.geometric.ok()) throw py::value_error("no pose: " + r.geometric.message);
    return LabeledRecordToJson({"", "", "geometric", "no model: geometric pose only"},
                               GeometricRecordToJson(r));
  }
  const NetConfig& cfg = model->net->config();
  const NetworkInput input =
      MakeNetworkInput(r, a, b, k0, k1, 0, 0, {cfg.image_width, cfg.image_height});
  const NetworkEstimate e = EstimateWithNetwork(model->net, input);
  if (!e.theta_f.allFinite() || !e.lambda_f.allFinite())
    throw py::value_error("no pose: the fused pose is not finite (degenerate input)");
  return LabeledRecordToJson({"", "", "fused", ""}, NetworkRecordToJson(r, e));
}

py::dict Fuse(const PoseVector& theta_g, const PoseVector& lambda_g, const PoseVector& theta_d,
              const PoseVector& lambda_d) {
  for (const PoseVector* v : {&theta_g, &lambda_g, &theta_d, &lambda_d})
    if (!v->allFinite()) throw py::value_error("fuse: every input must be finite");
  if ((lambda_g.array() < 0).any() || (lambda_d.array() < 0).any())
    throw py::value_error("fuse: inverse variances must be >= 0 (0: that branch failed)");
  const auto row = [](const PoseVector& v) {
    return torch::from_blob(const_cast<double*>(v.data()), {1, kNumPoseParams}, torch::kFloat64)
        .clone();
  };
  torch::NoGradGuard no_grad;
  const FusedPose f = FusePose(row(theta_g), LogInverseVariance(row(lambda_g)), row(theta_d),
                               LogInverseVariance(row(lambda_d)));
  const auto vec = [](const torch::Tensor& t) {
    PoseVector v;
    const torch::Tensor c = t.to(torch::kFloat64).contiguous();
    for (int i = 0; i < kNumPoseParams; ++i) v[i] = c[0][i].item<double>();
    return v;
  };
  py::dict d;
  d["theta_f"] = vec(f.theta);
  d["lambda_f"] = PoseVector(vec(f.log_lambda).array().exp());
  d["weight_g"] = vec(f.weight_g);
  return d;
}

}  // namespace

void BindNetwork(py::module_& m) {
  py::class_<Model>(m, "Model", "A uafusion model file: the network and its fusion settings")
      .def_static("_load", &LoadModelOrRaise, py::arg("path"))
      .def_readonly("path", &Model::path)
      .def("info", &ModelInfo, "path, config (the NetConfig as in the file), calibrated, sha256");
  m.def(
      "_pose",
      [](const py::handle& image0, const py::handle& image1, const py::handle& K0,
         const py::handle& K1, const py::handle& matches, Model* model, const py::handle& options,
         const std::string& shipped_correction) {
        return FromJson(Pose(image0, image1, K0, K1, matches, model, options, shipped_correction));
      },
      py::arg("image0"), py::arg("image1"), py::arg("K0"), py::arg("K1"), py::arg("matches"),
      py::arg("model"), py::arg("options"), py::arg("shipped_correction"));
  m.def("fuse", &Fuse, py::arg("theta_g"), py::arg("lambda_g"), py::arg("theta_d"),
        py::arg("lambda_d"),
        "The paper's per-parameter Bayes fusion (Eq. 4-5, circular for beta, yaw, pitch, roll): "
        "{'theta_f', 'lambda_f', 'weight_g'}; a lambda of 0 marks a failed branch");
}

}  // namespace uafusion::python

// The geometric half from Python: estimate_relative_pose on the user's correspondences (PoseLib's
// and pycolmap's shape), SIFT matching on numpy images, and the pairs-file reader. The GIL is
// released while C++ computes, so Python threads solve pairs in parallel.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstring>

#include "bindings.h"
#include "numpy_input.h"
#include "numpy_output.h"
#include "uafusion/features/image_loading.h"
#include "uafusion/features/sift_matcher.h"
#include "uafusion/io/pairs_file.h"
#include "uafusion/io/result_json.h"
#include "uafusion/pipeline/geometric_pose.h"
#include "uafusion/util/allocator_tuning.h"
#include "uafusion/util/timer.h"

namespace uafusion::python {

namespace {

py::dict UncertaintyFlags(const PoseUncertainty& u) {
  py::dict d;
  d["valid"] = u.valid;
  d["ill_conditioned"] = u.ill_conditioned;
  d["points_ill_conditioned"] = u.points_ill_conditioned;
  d["rank_deficient"] = u.rank_deficient;
  d["condition_number"] = u.condition_number;
  return d;
}

// Every field of the geometric result; `pose`, theta, lambda and covariance are None on failure.
py::dict ResultDict(const GeometricPoseResult& r) {
  py::dict d;
  d["status"] = ToString(r.status);
  d["message"] = r.message;
  d["num_matches"] = r.num_matches;
  d["num_ransac_inliers"] = r.num_ransac_inliers;
  d["num_inliers"] = r.num_inliers;
  // As in the JSON: None where it was not computed or is infinite (too few matches, no area).
  d["log10_nfa"] = std::isfinite(r.log10_nfa) ? py::cast(r.log10_nfa) : py::object(py::none());
  d["ransac"] = FromJson(RansacReportToJson(r.ransac_report, r.num_ransac_inliers));
  d["inlier_mask"] = ToBoolArray(r.inlier_mask);
  d["configuration"] = ToString(r.configuration);
  py::dict timings;
  timings["ransac"] = r.timings.ransac_ms;
  timings["refine"] = r.timings.refine_ms;
  timings["uncertainty"] = r.timings.uncertainty_ms;
  timings["total"] = r.timings.total_ms();
  d["timings_ms"] = timings;
  const bool ok = r.ok();
  d["cam1_from_cam0"] = ok ? py::object(PoseDict(r.pose)) : py::none();
  d["theta"] = ok ? py::cast(r.theta) : py::none();
  d["lambda"] = ok ? py::cast(r.uncertainty.inverse_variances) : py::none();
  // As in `geometric --json`: an unobservable direction has no finite covariance.
  const bool finite = r.uncertainty.valid && !r.uncertainty.rank_deficient;
  d["covariance"] = ok && finite ? py::cast(r.uncertainty.covariance) : py::none();
  d["uncertainty"] = UncertaintyFlags(r.uncertainty);
  d["sigma_scale"] = r.sigma_scale;
  d["sigma_correction"] =
      r.sigma_correction.empty() ? py::object(py::none()) : py::object(py::str(r.sigma_correction));
  d["inlier_sigma_px"] = r.inlier_sigma_px;
  d["h_ratio"] = r.h_ratio;
  d["median_parallax_deg"] = r.median_parallax_deg;
  d["parallax_snr"] = r.parallax_snr;
  d["planar_alternative_taken"] = r.planar_alternative_taken;
  d["planar_model_taken"] = r.planar_model_taken;
  // The plane model's likely minima (the planar twin), the reported pose first; [] with one.
  py::list minima;
  for (const WeightedMinimum& m : r.minima) {
    py::dict md;
    md["cam1_from_cam0"] = PoseDict(PoseFromTheta(m.theta));
    md["theta"] = py::cast(m.theta);
    md["covariance"] = py::cast(m.covariance);
    md["weight"] = m.weight;
    md["selection_weight"] = m.selection_weight;
    minima.append(md);
  }
  d["minima"] = minima;
  d["reselect_rounds"] = r.reselect_rounds;
  d["ba_iterations"] = r.ba_report.iterations;
  d["ba_converged"] = r.ba_report.converged;
  return d;
}

py::dict EstimateRelativePose(const py::handle& points0, const py::handle& points1,
                              const py::handle& camera0, const py::handle& camera1,
                              const py::handle& options, const py::handle& scores,
                              const std::string& shipped_correction) {
  const Correspondences c = CorrespondencesFromArrays(points0, points1, scores);
  const Camera k0 = CameraFromObject(camera0, "camera0");
  const Camera k1 = camera1.is_none() ? k0 : CameraFromObject(camera1, "camera1");
  const GeometricPoseOptions o = OptionsFromDict(options, shipped_correction).geometric;
  GeometricPoseResult r;
  {
    py::gil_scoped_release release;
    r = EstimateGeometricPose(c, k0, k1, o);
  }
  return ResultDict(r);
}

py::dict Match(const py::handle& image0, const py::handle& image1, const py::handle& options) {
  const cv::Mat a = ImageFromArray(image0, "image0"), b = ImageFromArray(image1, "image1");
  const SiftMatcherOptions o = OptionsFromDict(options, "").sift;
  SiftMatchResult r;
  double ms = 0.0;
  {
    py::gil_scoped_release release;
    const Timer timer;
    r = MatchSift(a, b, o);
    ms = timer.ElapsedMs();
  }
  const auto rows = [](const std::vector<Eigen::Vector2d>& v) {
    Eigen::MatrixX2d m(v.size(), 2);
    for (size_t i = 0; i < v.size(); ++i) m.row(i) = v[i];
    return m;
  };
  py::dict d;
  d["keypoints0"] = rows(r.keypoints0);
  d["keypoints1"] = rows(r.keypoints1);
  d["matches"] = r.match_of0;  // SuperGlue's layout: per keypoint of image 0, an index or -1
  d["points0"] = rows(r.matches.x0);
  d["points1"] = rows(r.matches.x1);
  d["scores"] = r.matches.score;
  d["num_keypoints0"] = r.num_keypoints0;
  d["num_keypoints1"] = r.num_keypoints1;
  d["time_ms"] = ms;
  return d;
}

// An image file as OpenCV reads it (BGR, 8-bit), through the checks `pose` makes first.
py::array_t<uint8_t> ReadImageFile(const std::string& path) {
  std::string err;
  std::optional<cv::Mat> img;
  {
    py::gil_scoped_release release;
    img = ReadImage(path, &err);
  }
  if (!img) throw py::value_error(err);
  const cv::Mat m = img->isContinuous() ? *img : img->clone();
  std::vector<py::ssize_t> shape = {m.rows, m.cols};
  if (m.channels() > 1) shape.push_back(m.channels());
  py::array_t<uint8_t> a(shape);
  std::memcpy(a.mutable_data(), m.data, m.total() * m.elemSize());
  return a;
}

py::list ReadPairs(const std::string& path) {
  std::string err;
  const auto pairs = ReadPairsFile(path, &err);
  if (!pairs) throw py::value_error(err);
  py::list out;
  for (const PairRecord& p : *pairs) {
    py::dict d;
    d["line"] = p.line;
    d["image0"] = p.image0;
    d["image1"] = p.image1;
    d["rot0"] = p.rot0;
    d["rot1"] = p.rot1;
    d["K0"] = p.has_intrinsics ? py::cast(p.camera0.K()) : py::none();
    d["K1"] = p.has_intrinsics ? py::cast(p.camera1.K()) : py::none();
    d["cam1_from_cam0"] = p.has_ground_truth ? py::cast(p.cam1_from_cam0) : py::none();
    out.append(d);
  }
  return out;
}

// The C++ call alone, `repeats` times on the same input: the baseline of bench/python_bench.py.
double TimeEstimate(const py::handle& points0, const py::handle& points1, const py::handle& camera0,
                    const py::handle& options, const std::string& shipped_correction, int repeats) {
  const Correspondences c = CorrespondencesFromArrays(points0, points1, py::none());
  const Camera k = CameraFromObject(camera0, "camera0");
  const GeometricPoseOptions o = OptionsFromDict(options, shipped_correction).geometric;
  py::gil_scoped_release release;
  const Timer timer;
  for (int i = 0; i < repeats; ++i) EstimateGeometricPose(c, k, k, o);
  return timer.ElapsedMs() / std::max(repeats, 1);
}

}  // namespace

void BindGeometry(py::module_& m) {
  m.def("_estimate_relative_pose", &EstimateRelativePose, py::arg("points0"), py::arg("points1"),
        py::arg("camera0"), py::arg("camera1"), py::arg("options"), py::arg("scores"),
        py::arg("shipped_correction"));
  m.def("_match", &Match, py::arg("image0"), py::arg("image1"), py::arg("options"));
  // A result whose log10_nfa is at or above this passed the a-contrario test only as a weak
  // consensus; max_log10_nfa=strict_max_log10_nfa refuses such poses (the CLI prints a note).
  m.attr("strict_max_log10_nfa") = GeometricPoseOptions::kStrictLog10Nfa;
  m.def("_time_estimate_relative_pose", &TimeEstimate, py::arg("points0"), py::arg("points1"),
        py::arg("camera0"), py::arg("options"), py::arg("shipped_correction"), py::arg("repeats"));
  m.def("read_image", &ReadImageFile, py::arg("path"),
        "An image file as an 8-bit numpy array (H x W x 3 BGR, as cv2.imread gives it), checked "
        "as `uafusion pose` checks it; ValueError with the reason when it cannot be read");
  m.def("keep_freed_memory", &KeepFreedMemoryForReuse,
        "For a script that owns its process: keeps the memory that each pair frees (SIFT's image "
        "pyramid, the BA problem) in the heap for the next pair, as the CLI does (glibc's "
        "mallopt: a 32 MiB mmap threshold and a 1 GiB trim threshold), and maps the first pair's "
        "SIFT memory in one call. match() and pose() on many pairs then pay far fewer page faults "
        "(docs/results.md). It retunes the allocator of the whole process, for good, which a "
        "library must not do unasked, so it is off until called. False where glibc refused or "
        "another C library is in use (nothing changes then).");
  m.def("read_pairs_file", &ReadPairs, py::arg("path"),
        "The SuperGlue pairs file: a list of dicts line, image0, image1 (resolved against the "
        "file's folder), rot0, rot1, K0, K1 (3x3 or None), cam1_from_cam0 (4x4 T_0to1 or None)");
}

}  // namespace uafusion::python

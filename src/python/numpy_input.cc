#include "numpy_input.h"

#include <fmt/format.h>
#include <pybind11/stl.h>  // params lists

#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <tuple>

#include "uafusion/io/sigma_correction_file.h"

namespace uafusion::python {

namespace {

// Element (i, j) of a 2-D array of T, through its strides.
template <typename T>
double At(const py::array& a, py::ssize_t i, py::ssize_t j) {
  const char* base = static_cast<const char*>(a.data());
  return *reinterpret_cast<const T*>(base + i * a.strides(0) + j * a.strides(1));
}

py::array AsArray(const py::handle& obj, const char* what) {
  if (!py::isinstance<py::array>(obj))
    throw py::type_error(fmt::format("{} must be a numpy array (got {})", what,
                                     py::str(py::type::of(obj)).cast<std::string>()));
  return py::reinterpret_borrow<py::array>(obj);
}

std::vector<Eigen::Vector2d> Points(const py::handle& obj, const char* what) {
  const py::array a = AsArray(obj, what);
  if (a.ndim() != 2 || a.shape(1) != 2)
    throw py::value_error(fmt::format("{} must be N x 2 pixel coordinates (got shape {})", what,
                                      py::str(obj.attr("shape")).cast<std::string>()));
  const bool f64 = a.dtype().is(py::dtype::of<double>());
  if (!f64 && !a.dtype().is(py::dtype::of<float>()))
    throw py::type_error(fmt::format("{} must be float32 or float64 (got {})", what,
                                     py::str(a.dtype()).cast<std::string>()));
  std::vector<Eigen::Vector2d> p(a.shape(0));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    for (int j = 0; j < 2; ++j) p[i][j] = f64 ? At<double>(a, i, j) : At<float>(a, i, j);
    if (!p[i].allFinite()) throw py::value_error(fmt::format("{} row {} is not finite", what, i));
  }
  return p;
}

}  // namespace

Correspondences CorrespondencesFromArrays(const py::handle& points0, const py::handle& points1,
                                          const py::handle& scores) {
  Correspondences c;
  c.x0 = Points(points0, "points0");
  c.x1 = Points(points1, "points1");
  if (c.x0.size() != c.x1.size())
    throw py::value_error(
        fmt::format("points0 and points1 differ in length ({} and {})", c.x0.size(), c.x1.size()));
  if (scores.is_none()) {
    c.score.assign(c.x0.size(), 1.0);
    return c;
  }
  const auto s = py::array_t<double, py::array::forcecast>::ensure(scores);
  if (!s || s.ndim() != 1 || static_cast<size_t>(s.shape(0)) != c.x0.size())
    throw py::value_error(fmt::format("scores must be a length-{} array", c.x0.size()));
  c.score.assign(s.data(), s.data() + s.shape(0));
  for (size_t i = 0; i < c.score.size(); ++i)
    if (!std::isfinite(c.score[i]))
      throw py::value_error(fmt::format("scores[{}] is not finite", i));
  return c;
}

namespace {

double Number(const py::dict& d, const char* key, const char* what) {
  if (!d.contains(key)) throw py::value_error(fmt::format("{} has no '{}'", what, key));
  return py::float_(d[key]).cast<double>();
}

Camera CameraFromDict(const py::dict& d, const char* what) {
  Camera c;
  if (!d.contains("model")) {
    c.fx = Number(d, "fx", what), c.fy = Number(d, "fy", what);
    c.cx = Number(d, "cx", what), c.cy = Number(d, "cy", what);
    return c;
  }
  const std::string model = py::str(d["model"]);
  if (!d.contains("params")) throw py::value_error(fmt::format("{} has no 'params'", what));
  const std::vector<double> p = d["params"].cast<std::vector<double>>();
  if (model == "PINHOLE" && p.size() == 4) return Camera{p[0], p[1], p[2], p[3]};
  if (model == "SIMPLE_PINHOLE" && p.size() == 3) return Camera{p[0], p[0], p[1], p[2]};
  throw py::value_error(fmt::format(
      "{}: model '{}' with {} params is not supported (PINHOLE fx,fy,cx,cy or SIMPLE_PINHOLE "
      "f,cx,cy: undistort the points first)",
      what, model, p.size()));
}

Camera CameraFromK(const py::handle& obj, const char* what) {
  const auto K = py::array_t<double, py::array::forcecast>::ensure(obj);
  if (!K || K.ndim() != 2 || K.shape(0) != 3 || K.shape(1) != 3)
    throw py::type_error(fmt::format(
        "{} must be a 3x3 K, a dict {{'fx','fy','cx','cy'}} or a uafusion.Camera", what));
  Eigen::Matrix3d M;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) M(r, c) = K.at(r, c);
  const auto cam = Camera::FromK(M);
  if (!cam)
    throw py::value_error(
        fmt::format("{} is not a pinhole K (expected [[fx,0,cx],[0,fy,cy],[0,0,1]])", what));
  return *cam;
}

}  // namespace

Camera CameraFromObject(const py::handle& obj, const char* what) {
  Camera c;
  if (py::isinstance<Camera>(obj))
    c = obj.cast<Camera>();
  else if (py::isinstance<py::dict>(obj))
    c = CameraFromDict(py::reinterpret_borrow<py::dict>(obj), what);
  else
    c = CameraFromK(obj, what);
  if (!c.IsValid())
    throw py::value_error(fmt::format(
        "{} needs focal lengths in [0.001, 1e8] px and |cx|, |cy| <= 1e8 (got {},{},{},{})", what,
        c.fx, c.fy, c.cx, c.cy));
  return c;
}

cv::Mat ImageFromArray(const py::handle& obj, const char* what) {
  const py::array a = AsArray(obj, what);
  if (!a.dtype().is(py::dtype::of<uint8_t>()))
    throw py::type_error(
        fmt::format("{} must be uint8 (got {})", what, py::str(a.dtype()).cast<std::string>()));
  const bool grey = a.ndim() == 2, bgr = a.ndim() == 3 && a.shape(2) == 3;
  if (!grey && !bgr)
    throw py::value_error(fmt::format("{} must be H x W (grey) or H x W x 3 (BGR)", what));
  const int channels = grey ? 1 : 3;
  // Rows may be padded (a crop of a bigger image), but not reversed or interleaved (a[::-1],
  // a[:, ::2]): OpenCV takes a positive row step over packed pixels only.
  const bool packed = a.strides(1) == channels && (grey || a.strides(2) == 1) &&
                      a.strides(0) >= a.shape(1) * channels;
  if (a.shape(0) < 1 || a.shape(1) < 1) throw py::value_error(fmt::format("{} is empty", what));
  const int type = grey ? CV_8UC1 : CV_8UC3;
  if (packed)
    return cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), type,
                   const_cast<void*>(a.data()), static_cast<size_t>(a.strides(0)));
  const auto c = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>::ensure(a);
  return cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), type,
                 const_cast<uint8_t*>(c.data()))
      .clone();
}

namespace {

using Setter = std::function<void(const py::handle&, ImagePairOptions*, std::string*, bool*)>;

// Each key a user may give and what it sets (the CLI's flag in the comment).
const std::map<std::string, Setter>& OptionSetters() {
  static const std::map<std::string, Setter> setters = {
      {"max_side", [](auto v, auto o, auto, auto) { o->max_side = v.template cast<int>(); }},
      {"max_features",
       [](auto v, auto o, auto, auto) { o->sift.max_features = v.template cast<int>(); }},
      {"ratio", [](auto v, auto o, auto, auto) { o->sift.ratio = v.template cast<double>(); }},
      {"root_sift",
       [](auto v, auto o, auto, auto) { o->sift.root_sift = v.template cast<bool>(); }},
      {"ransac",
       [](auto v, auto o, auto, auto) {
         const std::string name = py::str(v);
         const auto m = RansacMethodFromString(name);
         if (!m) throw py::value_error("options: unknown ransac method '" + name + "'");
         o->geometric.ransac.method = *m;
       }},
      {"threshold_px", [](auto v, auto o, auto,
                          auto) { o->geometric.ransac.threshold_px = v.template cast<double>(); }},
      {"confidence", [](auto v, auto o, auto,
                        auto) { o->geometric.ransac.confidence = v.template cast<double>(); }},
      {"ba_loss",
       [](auto v, auto o, auto, auto) {
         const std::string name = py::str(v);
         const auto l = RobustLossFromString(name);
         if (!l) throw py::value_error("options: unknown ba_loss '" + name + "'");
         o->geometric.ba.loss = *l;
       }},
      {"ba_solver",
       [](auto v, auto o, auto, auto) {
         const std::string name = py::str(v);
         const auto b = BaSolverFromString(name);
         if (!b) throw py::value_error("options: unknown ba_solver '" + name + "'");
         o->geometric.ba.solver = *b;
       }},
      {"ba_max_iterations",
       [](auto v, auto o, auto, auto) { o->geometric.ba.max_iterations = v.template cast<int>(); }},
      {"unconverged_ba_fails",
       [](auto v, auto o, auto, auto) {
         o->geometric.unconverged_ba_fails = v.template cast<bool>();
       }},
      {"reselect",
       [](auto v, auto o, auto, auto) {
         if (!v.template cast<bool>()) o->geometric.reselect_iterations = 0;
       }},
      {"planar_model",
       [](auto v, auto o, auto, auto) { o->geometric.planar_model = v.template cast<bool>(); }},
      {"solver_threads",
       [](auto v, auto o, auto, auto) { o->geometric.num_threads = v.template cast<int>(); }},
      {"min_inliers",
       [](auto v, auto o, auto, auto) { o->geometric.min_inliers = v.template cast<int>(); }},
      {"max_log10_nfa",
       [](auto v, auto o, auto, auto) { o->geometric.max_log10_nfa = v.template cast<double>(); }},
      {"unscaled", [](auto v, auto, auto, bool* unscaled) { *unscaled = v.template cast<bool>(); }},
      {"sigma_correction",
       [](auto v, auto, std::string* correction, auto) { *correction = py::str(v); }},
  };
  return setters;
}

std::string KnownKeys() {
  std::string keys;
  for (const auto& [k, _] : OptionSetters()) keys += (keys.empty() ? "" : ", ") + k;
  return keys;
}

// ResolveSigmaCorrection, with each file read, parsed and checksummed once while it stays
// unchanged: every call of the module resolves its options (155 us a call otherwise, on the
// shipped file). Called with the GIL held, which serializes the cache.
SigmaCorrection CachedSigmaCorrection(const std::string& choice, const std::string& shipped,
                                      bool unscaled) {
  struct Entry {
    std::filesystem::file_time_type mtime;
    SigmaCorrection correction;
  };
  static std::map<std::tuple<std::string, std::string, bool>, Entry> cache;
  const auto key = std::make_tuple(choice, shipped, unscaled);
  std::error_code ec;  // "none", or no file: nothing to cache, and nothing to read either
  const auto mtime = std::filesystem::last_write_time(choice == "auto" ? shipped : choice, ec);
  if (const auto it = cache.find(key); !ec && it != cache.end() && it->second.mtime == mtime)
    return it->second.correction;
  std::string err;
  const auto c = ResolveSigmaCorrection(choice, shipped, unscaled, &err);
  if (!c) throw py::value_error("options: sigma_correction: " + err);
  if (!ec) cache[key] = {mtime, *c};
  return *c;
}

// The stack level of the first frame outside the package's own wrappers (uafusion/__init__.py),
// so that a warning names the user's line whichever entry point called.
int CallerStackLevel() {
  int level = 1;
  py::object frame = py::reinterpret_borrow<py::object>(
      reinterpret_cast<PyObject*>(PyEval_GetFrame()));  // null where no Python code runs
  const std::string wrapper = "uafusion/__init__.py";
  while (frame && !frame.is_none()) {
    const std::string file = py::str(frame.attr("f_code").attr("co_filename"));
    if (file.size() < wrapper.size() ||
        file.compare(file.size() - wrapper.size(), wrapper.size(), wrapper) != 0)
      break;
    ++level;
    frame = frame.attr("f_back");
  }
  return level;
}

}  // namespace

void WarnAtCaller(const std::string& message) {
  if (PyErr_WarnEx(PyExc_UserWarning, message.c_str(), CallerStackLevel()))
    throw py::error_already_set();  // warnings turned into errors
}

ImagePairOptions OptionsFromDict(const py::handle& options, const std::string& shipped_correction) {
  ImagePairOptions o;
  std::string correction = "auto";
  bool unscaled = false;
  if (!options.is_none()) {
    if (!py::isinstance<py::dict>(options))
      throw py::type_error("options must be a dict (or None for the defaults)");
    for (const auto& [key, value] : py::reinterpret_borrow<py::dict>(options)) {
      const std::string k = py::str(key);
      const auto it = OptionSetters().find(k);
      if (it == OptionSetters().end())
        throw py::value_error("options: unknown key '" + k + "' (known: " + KnownKeys() + ")");
      try {
        it->second(value, &o, &correction, &unscaled);
      } catch (const py::cast_error&) {
        throw py::type_error("options: '" + k + "' has the wrong type");
      }
    }
  }
  o.geometric.uncertainty.scale_by_residual_variance = !unscaled;
  o.geometric.sigma_correction = CachedSigmaCorrection(correction, shipped_correction, unscaled);
  o.Check();  // std::invalid_argument: a ValueError with Check()'s message
  const std::string mismatch =
      SigmaCorrectionRansacMismatch(o.geometric.sigma_correction, o.geometric.ransac.method);
  if (!mismatch.empty()) WarnAtCaller(mismatch);
  return o;
}

}  // namespace uafusion::python

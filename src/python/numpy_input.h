// What the Python module reads from Python objects: numpy arrays of points and images, cameras and
// option dicts. Each check raises one line naming the argument (TypeError for a wrong kind of
// object, ValueError for a bad value), the same words as the CLI where the CLI has the check.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <opencv2/core.hpp>
#include <string>

#include "uafusion/features/correspondences.h"
#include "uafusion/geometry/camera.h"
#include "uafusion/pipeline/image_pair_solver.h"

namespace uafusion::python {

namespace py = pybind11;

// Two N x 2 arrays of pixel coordinates (float32 or float64, any strides: read in place, never
// converted or copied by numpy) into correspondences; an optional length-N score array.
Correspondences CorrespondencesFromArrays(const py::handle& points0, const py::handle& points1,
                                          const py::handle& scores);

// A camera as users of OpenCV, PoseLib and pycolmap hold one: a 3 x 3 K (array-like), a dict
// {'fx', 'fy', 'cx', 'cy'}, a PoseLib/pycolmap dict {'model': 'PINHOLE' | 'SIMPLE_PINHOLE',
// 'params': [...]} or a uafusion.Camera. Checked with Camera::IsValid.
Camera CameraFromObject(const py::handle& obj, const char* what);

// An 8-bit image as OpenCV's Python binding gives one: H x W (grey) or H x W x 3 (BGR), wrapped
// without a copy when its rows are contiguous. The array must outlive the returned Mat.
cv::Mat ImageFromArray(const py::handle& obj, const char* what);

// The pipeline's options from a dict (None: the defaults, the CLI's). Keys, as the CLI's flags:
// max_side, max_features, ratio, root_sift, ransac, threshold_px, confidence, ba_loss, ba_solver,
// ba_max_iterations, reselect, unscaled, sigma_correction ("auto", "none" or a file; auto finds
// `shipped`), min_inliers. An unknown key is a ValueError listing the known ones.
ImagePairOptions OptionsFromDict(const py::handle& options, const std::string& shipped_correction);

// A UserWarning that names the user's line (past the package's own wrappers); raises where
// warnings are errors. Holds the GIL.
void WarnAtCaller(const std::string& message);

}  // namespace uafusion::python

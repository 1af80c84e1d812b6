// What the Python module hands back besides Eigen matrices (pybind11/eigen.h turns those into
// numpy arrays): boolean masks, and the JSON records the CLI prints as Python objects, so
// `uafusion.pose` and `pose --json` carry the same content by construction.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <nlohmann/json.hpp>

#include <vector>
#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion::python {

namespace py = pybind11;

// {'R': 3x3, 't': 3} of a cam1_from_cam0.
py::dict PoseDict(const RelativePose& pose);

py::array_t<bool> ToBoolArray(const std::vector<bool>& v);

// null -> None, numbers, strings, arrays -> list, objects -> dict (keys in the JSON's order).
py::object FromJson(const nlohmann::json& j);

}  // namespace uafusion::python

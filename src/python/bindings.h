// The parts of the Python module `uafusion._uafusion`, each adding its functions to the module.
#pragma once

#include <pybind11/pybind11.h>

namespace uafusion::python {

namespace py = pybind11;

void BindConventions(py::module_& m);  // Camera, theta_from_pose, pose_from_theta, errors, AUC
void BindGeometry(py::module_& m);     // estimate_relative_pose, match, the pairs-file reader
void BindNetwork(py::module_& m);      // Model, pose, fuse (LibTorch builds only)

}  // namespace uafusion::python

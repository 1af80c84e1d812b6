// uafusion._uafusion: the C++ half of the Python package `uafusion` (uafusion/__init__.py is the
// other: it finds the shipped files and documents the API).
#include "bindings.h"

PYBIND11_MODULE(_uafusion, m) {
  m.doc() = "uafusion: relative camera pose with an honest uncertainty (UA-Fusion, CVPR 2021)";
  uafusion::python::BindConventions(m);
  uafusion::python::BindGeometry(m);
#ifdef UAFUSION_WITH_TORCH
  uafusion::python::BindNetwork(m);
  m.attr("with_network") = true;
#else
  m.attr("with_network") = false;
#endif
}

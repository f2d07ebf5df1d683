// gausshand._gausshand: the extension module of the Python package `gausshand`
// (docs/python.md). pybind11 over the public C++ API; NumPy arrays in and out.
#include <pybind11/pybind11.h>

#include "bindings.h"
#include "gausshand/core/shipped_models.h"

PYBIND11_MODULE(_gausshand, m) {
  m.doc() = "gausshand: real-time model-based articulated hand tracking from depth images (docs/python.md)";
  m.attr("__version__") = GAUSSHAND_VERSION;
  m.def("models_dir", &gausshand::ShippedModelsDir,
        "The folder of the shipped models, forest and gesture files ($GAUSSHAND_MODELS_DIR when set).");
  gausshand::python::BindTypes(m);
  gausshand::python::BindTracker(m);
  gausshand::python::BindFiles(m);
}

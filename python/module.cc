// The Python module phri._phri (the package phri re-exports it; python/phri/__init__.py).
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "bindings.h"
#include "phri/config/config_io.h"
#include "phri/sim/yaml_reader.h"
#include "phri/tuning/distributed.h"
#include "phri/tuning/tuning_spec.h"
#include "phri/util/share_path.h"
#include "phri/version.h"

namespace phri::python {
std::vector<double> ToVector(const py::handle& values, const std::string& what) {
  py::array_t<double, py::array::c_style | py::array::forcecast> array;
  try {
    array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(values);
  } catch (const py::error_already_set&) {
  }
  if (!array || array.ndim() != 1) {
    throw py::value_error(what + ": expected a 1-D array of numbers");
  }
  return std::vector<double>(array.data(), array.data() + array.size());
}

}  // namespace phri::python

PYBIND11_MODULE(_phri, m) {
  namespace py = pybind11;
  using namespace phri::python;
  m.doc() = "phri: identify, tune and configure the controller of a hand-guided robot";
  m.attr("__version__") = phri::kVersion;
  m.attr("git_commit") = phri::kGitCommit;

  // Bad input is ValueError whatever the C++ type; the message is the C++ one.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const phri::ConfigError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const phri::ScenarioLoadError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const phri::tuning::SpecError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  // The package's __init__ passes $PHRI_SHARE_DIR and $PHRI_TIMING_TRACE here (the libraries
  // read no environment).
  m.def("_set_share_dir", &phri::SetRelocatedShareDir, py::arg("dir"),
        "The share folder searched first (\"\": none).");
  m.def("_enable_timing_trace", &phri::tuning::EnableTimingTrace, py::arg("path"),
        "Writes the bank evaluations' timing trace to `path` at exit (\"\": none).");

  RegisterConfig(m);
  RegisterSimulation(m);
  RegisterIdentification(m);
  RegisterTuning(m);
  RegisterController(m);
}

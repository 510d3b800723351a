// Shared pieces of the Python module's bindings (python/*.cc): the registration functions, the
// exception boundary and the zero-copy array helpers.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "phri/sim/operator_profile.h"
#include "phri/sim/scenario.h"

namespace phri::python {

namespace py = pybind11;

void RegisterConfig(py::module_& m);
void RegisterSimulation(py::module_& m);
void RegisterIdentification(py::module_& m);
void RegisterTuning(py::module_& m);
void RegisterController(py::module_& m);

/// A scenario / operator profile from a shipped name, a file (str or os.PathLike), a dict with
/// the file's keys, or the bound object itself (sim_bindings.cc).
sim::Scenario ScenarioFromPython(const py::handle& value);
sim::OperatorProfile OperatorFromPython(const py::handle& value);

/// The executable path the share/ lookup (ResolveShareFile) starts from: <prefix>/bin/phri of
/// the installed package (set by __init__.py), or "" in the build tree (the source tree's share/
/// is the fallback phri_core was built with).
const std::string& ShareExecutableHint();

/// Runs `f` and turns every std::exception it throws into ValueError with the same message: for
/// the loaders and option checks, whose failures are bad input (a missing file, a bad key, an
/// out-of-bounds value), whatever exception type the C++ code uses for them.
template <class F>
auto InputBoundary(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const py::error_already_set&) {
    throw;
  } catch (const py::builtin_exception&) {
    throw;
  } catch (const std::exception& e) {
    throw py::value_error(e.what());
  }
}

/// A 1-D float64 array viewing `data` without a copy; `owner` keeps the memory alive.
inline py::array_t<double> View(const std::vector<double>& data, const py::handle& owner) {
  return py::array_t<double>({static_cast<py::ssize_t>(data.size())}, {sizeof(double)}, data.data(),
                             owner);
}

/// Moves `value` to the heap and returns a capsule that owns it, for arrays that view its
/// members (View(…, capsule)).
template <class T>
std::pair<const T*, py::capsule> Own(T value) {
  auto owned = std::make_unique<T>(std::move(value));
  const T* pointer = owned.get();
  py::capsule capsule(owned.get(), [](void* p) { delete static_cast<T*>(p); });
  owned.release();
  return {pointer, std::move(capsule)};
}

/// A copy of a 1-D array-like as std::vector<double> (float64 after conversion); `what` names
/// it in the ValueError.
std::vector<double> ToVector(const py::handle& values, const std::string& what);

}  // namespace phri::python

// The runtime controller (phri::Controller), stepped from Python: to test a robot driver against
// the class that runs on the robot. The laser ranges are read in place from a float64 array.
#include <pybind11/stl.h>

#include <span>
#include <string>

#include "bindings.h"
#include "phri/control/controller.h"

namespace phri::python {
namespace {

using Ranges = py::array_t<double, py::array::c_style | py::array::forcecast>;

ControlOutput Step(Controller& controller, double stamp, double f_push, double f_pull,
                   double bar_angle, double u, double omega, double heading,
                   const py::object& ranges, const py::object& now) {
  SensorFrame frame;
  frame.stamp = stamp;
  frame.f_push = f_push;
  frame.f_pull = f_pull;
  frame.bar_angle = bar_angle;
  frame.u = u;
  frame.omega = omega;
  frame.heading = heading;
  // A contiguous float64 array is used in place; anything else is converted once.
  Ranges scan;
  if (!ranges.is_none()) {
    scan = Ranges::ensure(ranges);
    if (!scan || scan.ndim() != 1) throw py::value_error("ranges: expected a 1-D array");
    frame.ranges = std::span<const double>(scan.data(), static_cast<size_t>(scan.size()));
  }
  return controller.Update(frame, now.is_none() ? stamp : now.cast<double>());
}

}  // namespace

void RegisterController(py::module_& m) {
  py::class_<ControlOutput>(m, "ControlOutput",
                            "One cycle's command (u_d, omega_d) and every intermediate signal.")
      .def_readonly("u_d", &ControlOutput::u_d)
      .def_readonly("omega_d", &ControlOutput::omega_d)
      .def_property_readonly("status",
                             [](const ControlOutput& o) { return std::string(ToString(o.status)); })
      .def_property_readonly(
          "ok", [](const ControlOutput& o) { return o.status == ControllerStatus::kOk; })
      .def_readonly("saturated", &ControlOutput::saturated)
      .def_readonly("f_h", &ControlOutput::f_h)
      .def_readonly("theta_err", &ControlOutput::theta_err)
      .def_readonly("omega_b", &ControlOutput::omega_b)
      .def_readonly("u_vifh", &ControlOutput::u_vifh)
      .def_property_readonly("f_n", [](const ControlOutput& o) { return o.obstacle.f_n; })
      .def_property_readonly("f_t", [](const ControlOutput& o) { return o.obstacle.f_t; })
      .def_property_readonly("u_obj", [](const ControlOutput& o) { return o.obstacle.u_obj; })
      .def_property_readonly("omega_obj",
                             [](const ControlOutput& o) { return o.obstacle.omega_obj; })
      .def_readonly("u_err", &ControlOutput::u_err)
      .def_readonly("rho_err", &ControlOutput::rho_err)
      .def_readonly("u_rc", &ControlOutput::u_rc)
      .def_readonly("omega_rc", &ControlOutput::omega_rc)
      .def_property_readonly("monitor_limited",
                             [](const ControlOutput& o) { return o.monitor.limited; })
      .def_property_readonly("monitor_slowed",
                             [](const ControlOutput& o) { return o.monitor.slowed; })
      .def_property_readonly("monitor_scale",
                             [](const ControlOutput& o) { return o.monitor.scale; })
      .def("__repr__", [](const ControlOutput& o) {
        return "<phri.ControlOutput u_d=" + std::to_string(o.u_d) +
               " omega_d=" + std::to_string(o.omega_d) + " status=" + ToString(o.status) + ">";
      });

  py::class_<Controller>(m, "Controller", R"doc(
The runtime controller that runs on the robot (and inside the simulator), unchanged: sensor
frame -> filters -> admittance (eq. 1) -> obstacle field -> kinematic controller -> dynamic
compensation -> collision monitor. ValueError with every reason when the configuration is
invalid. update() never raises for bad sensor data: it commands a stop and says why in
ControlOutput.status.)doc")
      .def(py::init([](const ControllerConfig& config) {
             return InputBoundary([&] { return new Controller(config); });
           }),
           py::arg("config"))
      .def("update", &Step, py::kw_only(), py::arg("stamp"), py::arg("f_push") = 0.0,
           py::arg("f_pull") = 0.0, py::arg("bar_angle") = 0.0, py::arg("u") = 0.0,
           py::arg("omega") = 0.0, py::arg("heading") = 0.0, py::arg("ranges") = py::none(),
           py::arg("now") = py::none(),
           "One cycle at time `now` (default: `stamp`). ranges: laser.num_beams ranges [m], "
           "beam 0 at the right; +inf for no return.")
      .def("update_without_frame", &Controller::UpdateWithoutFrame, py::arg("now"),
           "A cycle in which no frame arrived: commands a safe stop.")
      .def("reset", &Controller::Reset)
      .def_property_readonly("config", &Controller::config);
}

}  // namespace phri::python

// Closed-loop simulation: scenarios and operator profiles (shipped names, files or dicts, read by
// the same strict parsers as the files) and Simulate, whose log comes back as numpy arrays
// viewing the C++ log (no copy).
#include <pybind11/stl.h>

#include <optional>
#include <string>

#include "bindings.h"
#include "phri/config/presets.h"
#include "phri/sim/simulator.h"
#include "phri/util/share_path.h"

namespace phri::python {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// A dict is written as JSON, which is YAML, and read by the file parser: the same keys, checks
// and messages as a file ("<dict>:1: key 'x': ...").
std::string DictToYaml(const py::handle& dict) {
  return py::cast<std::string>(py::module_::import("json").attr("dumps")(dict));
}

bool IsPath(const py::handle& value) {
  return py::isinstance<py::str>(value) ||
         py::isinstance(value, py::module_::import("os").attr("PathLike"));
}

std::string PathText(const py::handle& value) {
  return py::cast<std::string>(py::module_::import("os").attr("fspath")(value));
}

Scenario ToScenario(const py::handle& value) {
  if (py::isinstance<Scenario>(value)) return value.cast<Scenario>();
  if (py::isinstance<py::dict>(value)) {
    const std::string text = DictToYaml(value);
    return InputBoundary([&] { return ParseScenarioYaml(text, "<dict>"); });
  }
  if (!IsPath(value))
    throw py::type_error("scenario: expected a name, a path, a dict or a Scenario");
  const std::string name = PathText(value);
  return InputBoundary([&] { return LoadScenario(ResolveShareFile(name, "scenarios")); });
}

OperatorProfile ToOperator(const py::handle& value) {
  if (py::isinstance<OperatorProfile>(value)) return value.cast<OperatorProfile>();
  if (py::isinstance<py::dict>(value)) {
    const std::string text = DictToYaml(value);
    return InputBoundary([&] { return ParseOperatorProfileYaml(text, "<dict>"); });
  }
  if (!IsPath(value)) {
    throw py::type_error("operator: expected a name, a path, a dict or an Operator");
  }
  const std::string name = PathText(value);
  return InputBoundary([&] { return LoadOperatorProfile(ResolveShareFile(name, "operators")); });
}

py::dict SummaryDict(const SimulationSummary& summary) {
  return py::module_::import("json").attr("loads")(SummaryToJson(summary));
}

py::dict LogDict(SimulationLog log) {
  auto [owned, capsule] = Own(std::move(log));
  py::dict columns;
  for (const auto& info : SimulationLog::Columns()) {
    columns[info.name] = View(owned->*info.column, capsule);
  }
  return columns;
}

}  // namespace

Scenario ScenarioFromPython(const py::handle& value) { return ToScenario(value); }
OperatorProfile OperatorFromPython(const py::handle& value) { return ToOperator(value); }

void RegisterSimulation(py::module_& m) {
  py::class_<Scenario>(m, "Scenario",
                       "A simulation scenario (docs/simulation.md): map, start, route, goal, "
                       "time limit. From phri.load_scenario().")
      .def_readonly("name", &Scenario::name)
      .def_readonly("description", &Scenario::description)
      .def_readonly("source", &Scenario::source)
      .def_readwrite("duration", &Scenario::duration)
      .def_readwrite("person_start_time", &Scenario::person_start_time)
      .def_readwrite("laser_noise_std", &Scenario::laser_noise_std)
      .def_property_readonly(
          "start",
          [](const Scenario& s) { return py::make_tuple(s.start.x, s.start.y, s.start.psi); })
      .def_property_readonly("route",
                             [](const Scenario& s) {
                               py::list route;
                               for (const Waypoint& w : s.route) {
                                 route.append(py::make_tuple(w.point.x, w.point.y));
                               }
                               return route;
                             })
      .def_property_readonly("goal",
                             [](const Scenario& s) {
                               return py::make_tuple(s.goal.centre.x, s.goal.centre.y,
                                                     s.goal.radius);
                             })
      .def("__repr__", [](const Scenario& s) { return "<phri.Scenario " + s.name + ">"; });

  py::class_<OperatorProfile> op(
      m, "Operator",
      "The simulated person's parameters (docs/simulation.md, \"Person\"); SI units, angles "
      "in radians. From phri.load_operator(), or Operator() for the built-in healthy one.");
  op.def(py::init(&HealthyOperator))
      .def_readwrite("name", &OperatorProfile::name)
      .def_readwrite("description", &OperatorProfile::description)
      .def_readonly("source", &OperatorProfile::source);
#define PHRI_OPERATOR_FIELD(f) op.def_readwrite(#f, &OperatorProfile::f)
  PHRI_OPERATOR_FIELD(preferred_speed);
  PHRI_OPERATOR_FIELD(acceleration_time);
  PHRI_OPERATOR_FIELD(speed_gain);
  PHRI_OPERATOR_FIELD(feedforward);
  PHRI_OPERATOR_FIELD(push_strength);
  PHRI_OPERATOR_FIELD(pull_strength);
  PHRI_OPERATOR_FIELD(reaction_time);
  PHRI_OPERATOR_FIELD(heading_gain);
  PHRI_OPERATOR_FIELD(max_bar_angle);
  PHRI_OPERATOR_FIELD(waypoint_radius);
  PHRI_OPERATOR_FIELD(patience);
  PHRI_OPERATOR_FIELD(step_back_after);
  PHRI_OPERATOR_FIELD(step_back_distance);
  PHRI_OPERATOR_FIELD(step_back_speed);
  PHRI_OPERATOR_FIELD(force_noise_std);
  PHRI_OPERATOR_FIELD(bar_angle_noise_std);
#undef PHRI_OPERATOR_FIELD
  op.def(
        "problems",
        [](const OperatorProfile& p) {
          std::string error;
          return p.IsValid(&error) ? std::string() : error;
        },
        "Why the profile is invalid, or '' when it is valid.")
      .def(
          "to_dict",
          [](const OperatorProfile& p) {
            // The keys of the profile files (angles in degrees there).
            py::dict d;
            d["name"] = p.name;
            d["description"] = p.description;
            d["preferred_speed"] = p.preferred_speed;
            d["acceleration_time"] = p.acceleration_time;
            d["speed_gain"] = p.speed_gain;
            d["feedforward"] = p.feedforward;
            d["push_strength"] = p.push_strength;
            d["pull_strength"] = p.pull_strength;
            d["reaction_time"] = p.reaction_time;
            d["heading_gain"] = p.heading_gain;
            d["max_bar_angle_deg"] = p.max_bar_angle * kRadToDeg;
            d["waypoint_radius"] = p.waypoint_radius;
            d["patience"] = p.patience;
            d["step_back_after"] = p.step_back_after;
            d["step_back_distance"] = p.step_back_distance;
            d["step_back_speed"] = p.step_back_speed;
            d["force_noise_std"] = p.force_noise_std;
            d["bar_angle_noise_std_deg"] = p.bar_angle_noise_std * kRadToDeg;
            return d;
          },
          "The profile as a dict with the keys of share/operators/*.yaml (load_operator "
          "reads it back).")
      .def("__repr__", [](const OperatorProfile& p) { return "<phri.Operator " + p.name + ">"; });

  m.def(
      "scenario_names", [] { return ListShareNames("scenarios"); },
      "Names of the shipped scenarios (share/scenarios).");
  m.def(
      "operator_names", [] { return ListShareNames("operators"); },
      "Names of the shipped operator profiles (share/operators).");
  m.def("load_scenario", &ToScenario, py::arg("scenario"),
        "A scenario from a shipped name, a YAML file or a dict with the file's keys.");
  m.def("load_operator", &ToOperator, py::arg("operator"),
        "An operator profile from a shipped name, a YAML file or a dict with the file's keys.");

  m.def(
      "simulate",
      [](const py::object& config, const py::object& scenario, const py::object& person,
         std::uint64_t seed, bool sensor_noise, std::optional<bool> gaussian_zone,
         bool compare_gaussian_zone, double duration, const std::string& method, double rtol,
         double atol, bool stop_on_collision) {
        const ControllerConfig c =
            config.is_none() ? PresetByName("paper") : config.cast<ControllerConfig>();
        const Scenario s = ToScenario(scenario);
        const OperatorProfile p = ToOperator(person);
        SimulationOptions options;
        options.seed = seed;
        options.sensor_noise = sensor_noise;
        options.gaussian_zone = gaussian_zone;
        options.compare_gaussian_zone = compare_gaussian_zone;
        options.duration = duration;
        if (!SetOdeMethod(method, &options)) {
          throw py::value_error("method: expected 'dormand-prince', 'adams' or 'bdf', got '" +
                                method + "'");
        }
        options.relative_tolerance = rtol;
        options.absolute_tolerance = atol;
        options.stop_on_collision = stop_on_collision;
        if (std::string error; !options.IsValid(&error)) throw py::value_error(error);
        SimulationLog log;
        SimulationSummary summary;
        {
          // One run has no progress hook: Ctrl-C is acted on when it returns.
          py::gil_scoped_release release;
          summary = Simulate(c, s, p, options, &log);
        }
        if (summary.termination == Termination::kInvalidInput) {
          throw py::value_error(summary.message);
        }
        if (summary.termination == Termination::kIntegratorFailure) {
          throw std::runtime_error("the integrator failed: " + summary.message);
        }
        return py::make_tuple(LogDict(std::move(log)), SummaryDict(summary));
      },
      py::arg("config") = py::none(), py::arg("scenario") = "paper_corridor",
      py::arg("operator") = "healthy", py::kw_only(), py::arg("seed") = 1,
      py::arg("sensor_noise") = true, py::arg("gaussian_zone") = py::none(),
      py::arg("compare_gaussian_zone") = true, py::arg("duration") = 0.0,
      py::arg("method") = OdeMethodName(SimulationOptions{}.integrator, SimulationOptions{}.method),
      py::arg("rtol") = SimulationOptions{}.relative_tolerance,
      py::arg("atol") = SimulationOptions{}.absolute_tolerance, py::arg("stop_on_collision") = true,
      R"doc(One closed-loop run (phri simulate): returns (log, summary).

log: {column: numpy array}, one row per controller sample, the columns of docs/simulation.md
("Log columns"), viewing the C++ log without a copy. summary: the fields of
`phri simulate --summary` (termination, reached_goal, min_clearance_m, rms_force_n, ...).
config: a Config (default: the paper preset); scenario, operator: a name, a file, a dict or
an object. method: the plant's integrator, as `phri simulate --method`: 'dormand-prince' (the
default), 'adams' or 'bdf' (CVODES). ValueError for invalid input, RuntimeError when
the integrator fails.)doc");
}

}  // namespace phri::python

// Datasets (LoadDataset, or arrays), synthetic robot logs (GenerateRobotLog), robot
// identification (IdentifyRobot) and person identification (IdentifyPerson), with the options of
// `phri identify` / `phri identify-person` as keyword arguments.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "bindings.h"
#include "phri/config/presets.h"
#include "phri/identification/person_identification.h"
#include "phri/identification/robot_identification.h"
#include "phri/io/csv_writer.h"
#include "phri/io/dataset_loader.h"
#include "phri/io/typed_logs.h"
#include "phri/synthetic/robot_log_generator.h"

namespace phri::python {

using identification::ApparentAdmittance;
using identification::ApparentAdmittanceOptions;
using identification::ExperimentFit;
using identification::ExperimentFromLog;
using identification::FitStatistics;
using identification::IdentifyPerson;
using identification::IdentifyRobot;
using identification::InitialStateMode;
using identification::kNumPersonParameters;
using identification::OutputPair;
using identification::PersonIdentificationOptions;
using identification::PersonIdentificationSummary;
using identification::PersonParameterName;
using identification::RobotExperiment;
using identification::RobotIdentificationOptions;
using identification::RobotIdentificationSummary;

namespace {

using DatasetPtr = std::shared_ptr<Dataset>;
using SummaryPtr = std::shared_ptr<RobotIdentificationSummary>;
using PersonSummaryPtr = std::shared_ptr<PersonIdentificationSummary>;

// Ceres' per-iteration log on stdout, as `phri identify` gives it (the library reads no
// environment; the front ends do).
bool CeresProgressRequested() { return std::getenv("PHRI_CERES_PROGRESS") != nullptr; }

bool IsPath(const py::handle& value) {
  return py::isinstance<py::str>(value) ||
         py::isinstance(value, py::module_::import("os").attr("PathLike"));
}

std::string PathText(const py::handle& value) {
  return py::cast<std::string>(py::module_::import("os").attr("fspath")(value));
}

// The --map / --sample-time / --segment options (cli/dataset_source.cc) as keyword arguments:
// map is "u=w,ts=ts" or a dict, segment "10:40" or (begin, end) with None for an open end.
DatasetLoadOptions LoadOptions(const py::object& map, const py::object& sample_time,
                               const py::object& segment, LogKind kind) {
  DatasetLoadOptions options;
  options.kind = kind;
  return InputBoundary([&] {
    if (py::isinstance<py::str>(map)) {
      options.mapping = DatasetLoadOptions::ParseMap(map.cast<std::string>());
    } else if (!map.is_none()) {
      options.mapping = map.cast<std::map<std::string, std::string>>();
    }
    if (!sample_time.is_none()) options.sample_time = sample_time.cast<double>();
    if (py::isinstance<py::str>(segment)) {
      options.SetSegment(segment.cast<std::string>());
    } else if (!segment.is_none()) {
      const auto bounds = segment.cast<std::pair<std::optional<double>, std::optional<double>>>();
      options.t_begin = bounds.first;
      options.t_end = bounds.second;
    }
    if (std::string error; !options.IsValid(&error)) throw std::invalid_argument(error);
    return options;
  });
}

LogKind ParseKind(const std::string& kind) {
  if (kind == "robot") return LogKind::kRobot;
  if (kind == "interaction") return LogKind::kInteraction;
  if (kind == "any") return LogKind::kAny;
  throw py::value_error("kind: expected 'robot', 'interaction' or 'any', got '" + kind + "'");
}

// A dataset from arrays: t and any signals, validated as the loader's output is.
Dataset DatasetFromArrays(const py::dict& arrays, const std::string& source) {
  Dataset dataset;
  dataset.source = source;
  bool has_t = false;
  for (const auto& [key, value] : arrays) {
    const std::string name = py::cast<std::string>(key);
    if (name == "t") {
      dataset.t = ToVector(value, "t");
      has_t = true;
    } else {
      dataset.signals[name] = ToVector(value, name);
    }
  }
  if (!has_t) throw py::value_error(source + ": no 't' array");
  if (std::string error; !dataset.IsValid(&error)) throw py::value_error(error);
  return dataset;
}

Dataset ToDataset(const py::handle& item, const DatasetLoadOptions& load,
                  std::vector<std::string>* notes) {
  if (py::isinstance<Dataset>(item)) return item.cast<Dataset>();
  if (py::isinstance<py::dict>(item)) {
    return DatasetFromArrays(py::reinterpret_borrow<py::dict>(item), "<arrays>");
  }
  if (!IsPath(item)) {
    throw py::type_error("data: expected a path, a phri.Dataset or a dict of arrays");
  }
  const std::string path = PathText(item);
  Dataset dataset = InputBoundary([&] {
    py::gil_scoped_release release;
    return LoadDataset(path, load);
  });
  for (const std::string& note : dataset.notes) notes->push_back(path + ": " + note);
  return dataset;
}

std::vector<RobotExperiment> ToExperiments(const py::handle& items, const DatasetLoadOptions& load,
                                           std::vector<std::string>* notes) {
  std::vector<RobotExperiment> experiments;
  if (items.is_none()) return experiments;
  const bool single =
      IsPath(items) || py::isinstance<Dataset>(items) || py::isinstance<py::dict>(items);
  py::list list;
  if (single) {
    list.append(items);
  } else {
    for (const py::handle item : py::iter(items)) list.append(item);
  }
  for (const py::handle item : list) {
    const Dataset dataset = ToDataset(item, load, notes);
    experiments.push_back(
        InputBoundary([&] { return ExperimentFromLog(RobotLogFromDataset(dataset)); }));
  }
  return experiments;
}

RobotParams ToPhi(const py::handle& values, const std::string& what) {
  const std::vector<double> phi = ToVector(values, what);
  if (phi.size() != RobotParams::kSize) {
    throw py::value_error(what + ": expected 6 values phi1..phi6, got " +
                          std::to_string(phi.size()));
  }
  RobotParams params;
  std::copy(phi.begin(), phi.end(), params.phi.begin());
  if (std::string error; !params.IsValid(&error)) throw py::value_error(what + ": " + error);
  return params;
}

std::string JoinNames(const py::handle& names) {
  if (py::isinstance<py::str>(names)) return names.cast<std::string>();
  std::string joined;
  for (const py::handle name : names)
    joined += (joined.empty() ? "" : ",") + py::cast<std::string>(name);
  return joined;
}

template <std::size_t N>
py::array_t<double> Array(const std::array<double, N>& values) {
  return py::array_t<double>(static_cast<py::ssize_t>(N), values.data());
}

py::dict Pair(const OutputPair& p) {
  py::dict d;
  d["u"] = p.u;
  d["omega"] = p.omega;
  return d;
}

py::dict Statistics(const FitStatistics& s) {
  py::dict d;
  d["ok"] = s.ok;
  d["message"] = s.message;
  d["num_samples"] = s.num_samples;
  d["fit_percent"] = Pair(s.fit_percent);
  d["mse"] = Pair(s.mse);
  d["aic"] = s.aic;
  d["autocorrelation_u"] =
      py::array_t<double>(s.autocorrelation_u.size(), s.autocorrelation_u.data());
  d["autocorrelation_omega"] =
      py::array_t<double>(s.autocorrelation_omega.size(), s.autocorrelation_omega.data());
  d["autocorrelation_band"] = s.autocorrelation_band;
  d["lags_outside_band"] = py::make_tuple(s.lags_outside_band[0], s.lags_outside_band[1]);
  return d;
}

ApparentAdmittanceOptions DefaultAdmittance() { return {}; }

py::dict Admittance(const ApparentAdmittance& a) {
  py::dict d;
  d["ok"] = a.ok;
  d["message"] = a.message;
  d["output"] = a.output;
  d["mass"] = a.mass;
  d["damping"] = a.damping;
  d["mass_std"] = a.mass_std;
  d["damping_std"] = a.damping_std;
  d["time_constant_s"] = a.time_constant_s;
  d["delay_samples"] = a.delay_samples;
  d["sample_time_s"] = a.sample_time_s;
  d["force_scale"] = a.force_scale;
  d["fit_percent"] = a.fit_percent;
  d["rms_error"] = a.rms_error;
  d["num_samples"] = a.num_samples;
  return d;
}

void RegisterDataset(py::module_& m) {
  py::class_<Dataset, DatasetPtr>(m, "Dataset", R"doc(
A validated log: named signals on one time axis, in SI units (docs/datasets.md). Indexing gives
numpy arrays that view the C++ data (no copy): ds["t"], ds["u"]. Build one from arrays with
Dataset({"t": t, "u_ref": ..., ...}) or load a file with phri.load_dataset().)doc")
      .def(py::init([](const py::dict& arrays, const std::string& source) {
             return std::make_shared<Dataset>(DatasetFromArrays(arrays, source));
           }),
           py::arg("arrays"), py::arg("source") = "<arrays>")
      .def_readonly("source", &Dataset::source)
      .def_readonly("notes", &Dataset::notes)
      .def_property_readonly("num_commands", &Dataset::CommandCount)
      .def("__len__", &Dataset::size)
      .def("keys",
           [](const Dataset& d) {
             std::vector<std::string> keys = {"t"};
             for (const auto& [name, values] : d.signals) keys.push_back(name);
             return keys;
           })
      .def("__contains__",
           [](const Dataset& d, const std::string& name) { return name == "t" || d.Has(name); })
      .def("__getitem__",
           [](const py::object& self, const std::string& name) {
             const Dataset& d = self.cast<const Dataset&>();
             if (name == "t") return View(d.t, self);
             const auto it = d.signals.find(name);
             if (it == d.signals.end()) {
               throw py::key_error("'" + name + "' is not a signal of " + d.source);
             }
             return View(it->second, self);
           })
      .def(
          "to_csv", [](const Dataset& d, const std::string& path) { WriteDatasetCsv(path, d); },
          py::arg("path"), "Writes the CSV that load_dataset reads back exactly.")
      .def("__repr__", [](const Dataset& d) {
        return "<phri.Dataset " + d.source + ": " + std::to_string(d.size()) + " rows>";
      });

  m.def(
      "load_dataset",
      [](const py::object& path, const py::object& map, const py::object& sample_time,
         const py::object& segment, const std::string& kind, bool check_plausibility) {
        DatasetLoadOptions load = LoadOptions(map, sample_time, segment, ParseKind(kind));
        load.check_plausibility = check_plausibility;
        const std::string file = PathText(path);
        return InputBoundary([&] {
          py::gil_scoped_release release;
          return std::make_shared<Dataset>(LoadDataset(file, load));
        });
      },
      py::arg("path"), py::kw_only(), py::arg("map") = py::none(),
      py::arg("sample_time") = py::none(), py::arg("segment") = py::none(),
      py::arg("kind") = "robot", py::arg("check_plausibility") = true,
      R"doc(Loads a CSV or MAT log (phri identify's --map, --sample-time, --segment).

map: "u_ref=uref_c,omega_ref=wref_c,u=u,omega=w,ts=ts" or a dict; segment: "10:40" or
(begin, end); kind: "robot" (needs u_ref, omega_ref, u, omega), "interaction" or "any".
ValueError naming the file and line or variable for bad data.)doc");

  m.def(
      "generate_robot_log",
      [](const std::string& excitation, double duration, double rate_hz, const py::object& phi,
         double delay, double noise_u, double noise_omega, std::uint64_t seed, double time_jitter,
         double u_mean, double u_amplitude, double omega_mean, double omega_amplitude,
         const py::object& initial_velocity) {
        RobotLogOptions options;
        if (!ParseExcitationType(excitation, &options.excitation.type)) {
          throw py::value_error("excitation: expected steps, multisine or chirp, got '" +
                                excitation + "'");
        }
        options.excitation.duration_s = duration;
        options.excitation.rate_hz = rate_hz;
        options.excitation.time_jitter = time_jitter;
        options.excitation.u_mean = u_mean;
        options.excitation.u_amplitude = u_amplitude;
        options.excitation.omega_mean = omega_mean;
        options.excitation.omega_amplitude = omega_amplitude;
        if (!phi.is_none()) options.phi = ToPhi(phi, "phi");
        options.delay_s = delay;
        options.noise_u = noise_u;
        options.noise_omega = noise_omega;
        options.seed = seed;
        if (!initial_velocity.is_none()) {
          const std::vector<double> v = ToVector(initial_velocity, "initial_velocity");
          if (v.size() != 2) throw py::value_error("initial_velocity: expected [u, omega]");
          options.initial_velocity = Vector2(v[0], v[1]);
        }
        return InputBoundary([&] {
          py::gil_scoped_release release;
          return std::make_shared<Dataset>(GenerateRobotLog(options));
        });
      },
      py::kw_only(), py::arg("excitation") = "steps", py::arg("duration") = 60.0,
      py::arg("rate_hz") = 10.0, py::arg("phi") = py::none(), py::arg("delay") = 0.0,
      py::arg("noise_u") = 0.0, py::arg("noise_omega") = 0.0, py::arg("seed") = 1,
      py::arg("time_jitter") = 0.0, py::arg("u_mean") = ExcitationOptions{}.u_mean,
      py::arg("u_amplitude") = ExcitationOptions{}.u_amplitude,
      py::arg("omega_mean") = ExcitationOptions{}.omega_mean,
      py::arg("omega_amplitude") = ExcitationOptions{}.omega_amplitude,
      py::arg("initial_velocity") = py::none(),
      "A synthetic robot log with known answers (phri generate): default phi is the paper's "
      "Pioneer 3AT.");
}

void RegisterRobotIdentification(py::module_& m) {
  py::class_<ExperimentFit>(m, "ExperimentFit")
      .def_readonly("name", &ExperimentFit::name)
      .def_property_readonly("initial_velocity",
                             [](const ExperimentFit& e) {
                               return py::make_tuple(e.initial_velocity[0], e.initial_velocity[1]);
                             })
      .def_property_readonly("statistics",
                             [](const ExperimentFit& e) { return Statistics(e.statistics); })
      .def_property_readonly(
          "simulated", [](const ExperimentFit& e) -> const auto& { return e.simulated; },
          py::return_value_policy::reference_internal,
          "N x 2 [u_sim, omega_sim] at the experiment's samples (a view, no copy).");

  using S = RobotIdentificationSummary;
  py::class_<S, SummaryPtr>(m, "IdentificationResult", R"doc(
The result of phri.identify(): the fields of the `phri identify --report` JSON
(docs/identification.md) as attributes; NaN where the report has null.)doc")
      .def_readonly("success", &S::success)
      .def_readonly("termination", &S::termination)
      .def_readonly("message", &S::message)
      .def_property_readonly("phi", [](const S& s) { return Array(s.phi.phi); })
      .def_property_readonly(
          "sigma", [](const S& s) { return Array(s.uncertainty.stddev); },
          "Standard deviations of phi; NaN for fixed or not identifiable.")
      .def_property_readonly(
          "ci95",
          [](const S& s) {
            py::array_t<double> ci({RobotParams::kSize, 2});
            auto r = ci.mutable_unchecked<2>();
            for (int i = 0; i < RobotParams::kSize; ++i) {
              r(i, 0) = s.uncertainty.ci95_lower[i];
              r(i, 1) = s.uncertainty.ci95_upper[i];
            }
            return ci;
          },
          "6 x 2 [lower, upper] 95 % intervals (Student t).")
      .def_property_readonly(
          "correlation", [](const S& s) -> Eigen::MatrixXd { return s.uncertainty.correlation; })
      .def_property_readonly("covariance",
                             [](const S& s) -> Eigen::MatrixXd { return s.uncertainty.covariance; })
      .def_property_readonly("fixed", [](const S& s) { return s.fixed; })
      .def_property_readonly("identifiable", [](const S& s) { return s.uncertainty.identifiable; })
      .def_property_readonly("at_bound", [](const S& s) { return s.uncertainty.at_bound; })
      .def_property_readonly("not_identifiable",
                             [](const S& s) { return s.uncertainty.not_identifiable; })
      .def_property_readonly("condition_number",
                             [](const S& s) { return s.uncertainty.condition_number; })
      .def_property_readonly("residual_variance",
                             [](const S& s) { return s.uncertainty.residual_variance; })
      .def_readonly("delay", &S::delay_s)
      .def_readonly("delay_estimated", &S::delay_estimated)
      .def_property_readonly(
          "delay_scan",
          [](const S& s) {
            py::array_t<double> scan(
                {static_cast<py::ssize_t>(s.delay_scan.size()), py::ssize_t{2}});
            auto r = scan.mutable_unchecked<2>();
            for (size_t i = 0; i < s.delay_scan.size(); ++i) {
              r(i, 0) = s.delay_scan[i].delay;
              r(i, 1) = s.delay_scan[i].cost;
            }
            return scan;
          },
          "N x 2 [delay_s, cost] of every delay the search evaluated.")
      .def_property_readonly(
          "output_sigma",
          [](const S& s) { return py::make_tuple(s.output_sigma[0], s.output_sigma[1]); })
      .def_property_readonly("fit_percent",
                             [](const S& s) { return Pair(s.estimation.fit_percent); })
      .def_property_readonly("validation_fit_percent",
                             [](const S& s) -> py::object {
                               if (!s.validation) return py::none();
                               return Pair(s.validation->fit_percent);
                             })
      .def_property_readonly("estimation", [](const S& s) { return Statistics(s.estimation); })
      .def_property_readonly("validation",
                             [](const S& s) -> py::object {
                               if (!s.validation) return py::none();
                               return Statistics(*s.validation);
                             })
      .def_readonly("experiments", &S::experiments)
      .def_readonly("validation_experiments", &S::validation_experiments)
      .def_property_readonly(
          "equation_error",
          [](const S& s) {
            py::dict d;
            d["ok"] = s.equation_error.ok;
            d["message"] = s.equation_error.message;
            d["phi"] = Array(s.equation_error.phi.phi);
            d["fit_percent"] = Pair(s.equation_error_fit.fit_percent);
            return d;
          },
          "The equation-error least-squares start and its free-run fit %.")
      .def_property_readonly(
          "baselines",
          [](const S& s) {
            py::dict d;
            for (const S::BaselineFit& b : s.baselines) {
              py::dict entry;
              entry["phi"] = Array(b.phi.phi);
              entry["delay"] = b.delay;
              entry["ok"] = b.statistics.ok;
              entry["fit_percent"] = Pair(b.statistics.fit_percent);
              entry["validation_fit_percent"] =
                  b.validation ? py::object(Pair(b.validation->fit_percent)) : py::none();
              d[py::str(b.name)] = std::move(entry);
            }
            return d;
          },
          "{name: {phi, delay, ok, fit_percent, validation_fit_percent}} of the baselines.")
      .def_readonly("num_iterations", &S::num_iterations)
      .def_readonly("time_s", &S::time_s)
      .def_readonly("notes", &S::notes)
      .def("report", &S::FullReport, "The terminal table of phri identify.")
      .def("brief", &S::BriefReport)
      .def("to_json", &S::ToJson, py::arg("indent") = 2, "The --report JSON text.")
      .def("to_dict", [](const S& s) { return Json(s.ToJson()); })
      .def(
          "to_config",
          [](const S& s, const py::object& base) {
            if (!s.success) {
              throw std::runtime_error("identification failed (" + s.termination +
                                       "): " + s.message + "; no configuration");
            }
            ControllerConfig config =
                base.is_none() ? PresetByName("paper") : base.cast<ControllerConfig>();
            config.robot = s.phi;
            return config;
          },
          py::arg("base") = py::none(),
          "A configuration with the identified phi: `base` (default: the paper preset, as "
          "phri identify --out) with robot.phi1..phi6 replaced (as --into).")
      .def("__repr__",
           [](const S& s) { return "<phri.IdentificationResult " + s.BriefReport() + ">"; });

  m.def(
      "identify",
      [](const py::object& data, const py::object& validate, const py::object& delay,
         double delay_max, const py::object& fix, const py::object& start, const py::object& sigma,
         const std::string& initial_state, const py::object& baselines, const std::string& method,
         double rtol, double atol, int max_iterations, const py::object& map,
         const py::object& sample_time, const py::object& segment) {
        RobotIdentificationOptions options;
        options.solver_progress = CeresProgressRequested();
        std::string error;
        if (!fix.is_none() &&
            !RobotIdentificationOptions::ParseFixed(JoinNames(fix), &options.fixed, &error)) {
          throw py::value_error("fix: " + error);
        }
        if (py::isinstance<py::str>(delay)) {
          if (delay.cast<std::string>() != "auto") {
            throw py::value_error("delay: expected seconds or 'auto', got '" +
                                  delay.cast<std::string>() + "'");
          }
          options.estimate_delay = true;
          options.delay_max = delay_max;
        } else {
          try {
            options.delay = delay.cast<double>();
          } catch (const py::cast_error&) {
            throw py::value_error("delay: expected seconds or 'auto'");
          }
        }
        if (initial_state == "estimated") {
          options.initial_state = InitialStateMode::kEstimated;
        } else if (initial_state != "measured") {
          throw py::value_error("initial_state: expected 'measured' or 'estimated', got '" +
                                initial_state + "'");
        }
        if (!start.is_none()) options.initial_params = ToPhi(start, "start");
        if (!sigma.is_none()) {
          const std::vector<double> s = ToVector(sigma, "sigma");
          if (s.size() != 2) throw py::value_error("sigma: expected [sigma_u, sigma_omega]");
          options.output_sigma = Vector2(s[0], s[1]);
        }
        if (!baselines.is_none()) {
          for (const auto& [name, phi] : baselines.cast<py::dict>()) {
            const std::string label = py::cast<std::string>(name);
            options.baselines.push_back({label, ToPhi(phi, "baselines[" + label + "]"), 0.0});
          }
        }
        if (!SetOdeMethod(method, &options)) {
          throw py::value_error("method: expected 'dormand-prince', 'adams' or 'bdf', got '" +
                                method + "'");
        }
        options.relative_tolerance = rtol;
        options.absolute_tolerance = atol;
        options.max_num_iterations = max_iterations;
        if (!options.IsValid(&error)) throw py::value_error(error);

        const DatasetLoadOptions load = LoadOptions(map, sample_time, segment, LogKind::kRobot);
        std::vector<std::string> notes;
        const std::vector<RobotExperiment> experiments = ToExperiments(data, load, &notes);
        const std::vector<RobotExperiment> validation = ToExperiments(validate, load, &notes);
        if (experiments.empty()) throw py::value_error("data: no estimation log given");

        auto summary = std::make_shared<S>();
        *summary = RunInterruptible(
            &options.interruption, [&] { return IdentifyRobot(experiments, options, validation); });
        if (!summary->success) {
          const std::string what =
              "identification failed (" + summary->termination + "): " + summary->message;
          if (summary->termination == "INVALID_INPUT") throw py::value_error(what);
          throw std::runtime_error(what);
        }
        summary->notes.insert(summary->notes.begin(), notes.begin(), notes.end());
        return summary;
      },
      py::arg("data"), py::arg("validate") = py::none(), py::kw_only(), py::arg("delay") = 0.0,
      py::arg("delay_max") = RobotIdentificationOptions{}.delay_max, py::arg("fix") = py::none(),
      py::arg("start") = py::none(), py::arg("sigma") = py::none(),
      py::arg("initial_state") = "measured", py::arg("baselines") = py::none(),
      py::arg("method") = "dormand-prince",
      py::arg("rtol") = RobotIdentificationOptions{}.relative_tolerance,
      py::arg("atol") = RobotIdentificationOptions{}.absolute_tolerance,
      py::arg("max_iterations") = RobotIdentificationOptions{}.max_num_iterations,
      py::arg("map") = py::none(), py::arg("sample_time") = py::none(),
      py::arg("segment") = py::none(),
      R"doc(Identifies phi1..phi6 (phri identify; docs/identification.md).

data, validate: one log or a list; each a path (CSV, MAT; read with map / sample_time /
segment), a phri.Dataset, or a dict of arrays t, u_ref, omega_ref, u, omega. delay: seconds
or "auto" (estimated in [0, delay_max]). fix: "phi3,phi5" or a list. start: 6 values.
sigma: (sigma_u, sigma_omega), default estimated. baselines: {name: phi} also simulated.
ValueError for refused data or options, RuntimeError when the fit fails.)doc");
}

void RegisterPersonIdentification(py::module_& m) {
  using S = PersonIdentificationSummary;
  py::class_<S, PersonSummaryPtr>(m, "PersonResult", R"doc(
The result of phri.identify_person(): the fitted operator profile, each parameter with its
standard deviation, the apparent admittance and the fit of the force (docs/identification.md,
"The person").)doc")
      .def_readonly("success", &S::success)
      .def_readonly("termination", &S::termination)
      .def_readonly("message", &S::message)
      .def_readonly("iterations", &S::iterations)
      .def_readonly("profile", &S::profile, "The fitted profile (a phri.Operator).")
      .def_readonly("person_start_time", &S::person_start_time)
      .def_property_readonly(
          "parameters",
          [](const S& s) {
            py::dict d;
            for (int i = 0; i < kNumPersonParameters; ++i) {
              py::dict p;
              p["value"] = s.value[i];
              p["initial"] = s.initial_value[i];
              p["std"] = s.stddev[i];
              p["ci95"] = py::make_tuple(s.ci95_lower[i], s.ci95_upper[i]);
              p["estimated"] = s.estimated[i];
              p["identifiable"] = s.identifiable[i];
              d[PersonParameterName(i)] = std::move(p);
            }
            return d;
          },
          "{name: {value, initial, std, ci95, estimated, identifiable}}.")
      .def_readonly("not_identifiable", &S::not_identifiable)
      .def_readonly("notes", &S::notes)
      .def_property_readonly("correlation", [](const S& s) { return s.correlation; })
      .def_readonly("wanted_push", &S::wanted_push)
      .def_readonly("wanted_push_std", &S::wanted_push_std)
      .def_readonly("feedforward_held", &S::feedforward_held)
      .def_readonly("force_fit_percent", &S::force_fit_percent)
      .def_readonly("force_rms_residual", &S::force_rms_residual)
      .def_readonly("num_samples", &S::num_samples)
      .def_property_readonly(
          "simulated_force",
          [](const py::object& self) { return View(self.cast<const S&>().simulated_force, self); },
          "The fitted model's force along the log [N] (a view, no copy).")
      .def_property_readonly("admittance_velocity",
                             [](const S& s) { return Admittance(s.admittance_velocity); })
      .def_property_readonly("admittance_output",
                             [](const S& s) -> py::object {
                               if (!s.admittance_output) return py::none();
                               return Admittance(*s.admittance_output);
                             })
      .def("report", &S::FullReport)
      .def("brief", &S::BriefReport)
      .def("to_json", &S::ToJson)
      .def("to_dict", [](const S& s) { return Json(s.ToJson()); })
      .def("__repr__", [](const S& s) { return "<phri.PersonResult " + s.BriefReport() + ">"; });

  m.def(
      "identify_person",
      [](const py::object& data, const py::object& scenario, const py::object& person,
         const py::object& fix, const std::string& force_column, double force_scale,
         int max_iterations, const std::string& name, const py::object& map,
         const py::object& sample_time, const py::object& segment) {
        PersonIdentificationOptions options;
        options.solver_progress = CeresProgressRequested();
        std::string error;
        if (!fix.is_none() &&
            !PersonIdentificationOptions::ParseFixed(JoinNames(fix), &options.fixed, &error)) {
          throw py::value_error("fix: " + error);
        }
        options.initial = OperatorFromPython(person);
        if (!scenario.is_none()) options.scenario = ScenarioFromPython(scenario);
        options.admittance.force_scale = force_scale;
        options.max_num_iterations = max_iterations;
        if (!options.IsValid(&error)) throw py::value_error(error);

        const DatasetLoadOptions load = LoadOptions(map, sample_time, segment, LogKind::kAny);
        std::vector<std::string> notes;
        const Dataset dataset = ToDataset(data, load, &notes);
        const InteractionLog log =
            InputBoundary([&] { return InteractionLogFromDataset(dataset, force_column); });
        auto summary = std::make_shared<S>();
        *summary =
            RunInterruptible(&options.interruption, [&] { return IdentifyPerson(log, options); });
        if (!summary->success) {
          throw std::runtime_error("person fit failed (" + summary->termination +
                                   "): " + summary->message);
        }
        summary->profile.name = name;
        summary->profile.description = "identified from " + dataset.source;
        notes.insert(notes.end(), log.notes.begin(), log.notes.end());
        summary->notes.insert(summary->notes.begin(), notes.begin(), notes.end());
        return summary;
      },
      py::arg("data"), py::kw_only(), py::arg("scenario") = py::none(),
      py::arg("operator") = "healthy", py::arg("fix") = py::none(), py::arg("force_column") = "",
      py::arg("force_scale") = DefaultAdmittance().force_scale,
      py::arg("max_iterations") = PersonIdentificationOptions{}.max_num_iterations,
      py::arg("name") = "identified", py::arg("map") = py::none(),
      py::arg("sample_time") = py::none(), py::arg("segment") = py::none(),
      R"doc(Fits the simulated person and the apparent admittance to an interaction log
(phri identify-person). data: a path, a phri.Dataset or a dict of arrays (t, u, x, y, psi,
bar_angle and a force); scenario: the route (name, file, dict or Scenario; default: the logged
path); operator: start values. The result's profile can be passed to simulate() and tune.)doc");
}

}  // namespace

void RegisterIdentification(py::module_& m) {
  RegisterDataset(m);
  RegisterRobotIdentification(m);
  RegisterPersonIdentification(m);
}

}  // namespace phri::python

// Tuning (phri tune): a TuningSession from the profile, spec and robot files, the NLopt search
// (tuning::Tune) with a Python progress callback, and the export of the chosen gains.
//
// The search reports progress after every evaluation, from the calling thread; that hook takes
// the GIL, calls the user's callback and PyErr_CheckSignals, and on Ctrl-C (or an exception in
// the callback) sets the tuner's stop flag: the search ends cleanly after that evaluation and
// the exception is raised when Tune returns.
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <atomic>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "bindings.h"
#include "phri/tuning/certification.h"
#include "phri/tuning/export.h"
#include "phri/tuning/session.h"
#include "phri/tuning/tuner.h"
#include "phri/tuning/validation.h"

namespace phri::python {
namespace {

struct TuningResult {
  std::shared_ptr<tuning::TuningSession> session;
  tuning::TuningSummary summary;
};
using TuningResultPtr = std::shared_ptr<TuningResult>;

py::dict Cost(const tuning::CostBreakdown& c) {
  py::dict d;
  d["ok"] = c.ok;
  d["feasible"] = c.feasible;
  d["message"] = c.message;
  d["comfort"] = c.comfort;
  d["error"] = c.error;
  d["penalty"] = c.penalty;
  d["total"] = c.total;
  py::dict raw, normalised;
  for (int i = 0; i < tuning::kNumTerms; ++i) {
    raw[tuning::TermName(i)] = c.raw[i];
    normalised[tuning::TermName(i)] = c.normalised[i];
  }
  d["raw"] = raw;
  d["normalised"] = normalised;
  d["num_runs"] = c.num_runs;
  d["failed_runs"] = c.failed_runs;
  d["collision_runs"] = c.collision_runs;
  d["goal_missed_runs"] = c.goal_missed_runs;
  d["min_clearance_m"] = c.min_clearance_m;
  d["max_speed"] = c.max_speed;
  d["monitor_limited_fraction"] = c.monitor_limited_fraction;
  d["monitor_excess"] = c.monitor_excess;
  return d;
}

py::dict Progress(const tuning::TuningProgress& p) {
  py::dict d;
  d["evaluations"] = p.evaluations;
  d["max_evaluations"] = p.max_evaluations;
  d["stage"] = p.stage;
  d["num_stages"] = p.num_stages;
  d["stage_label"] = p.stage_label;
  d["best_total"] = p.best_total;
  d["best_feasible"] = p.best_feasible;
  d["elapsed_s"] = p.elapsed_s;
  d["remaining_s"] = p.remaining_s;
  d["replaying"] = p.replaying;
  return d;
}

const tuning::EvaluationRecord& Record(const TuningResult& r, int id) {
  if (id < 0 || id >= static_cast<int>(r.summary.history.size())) {
    throw py::index_error("evaluation " + std::to_string(id) + " is not in the history (0.." +
                          std::to_string(r.summary.history.size()) + ")");
  }
  return r.summary.history[static_cast<size_t>(id)];
}

}  // namespace

void RegisterTuning(py::module_& m) {
  py::class_<TuningResult, TuningResultPtr>(m, "TuningResult", R"doc(
The result of phri.tune(): the summary of the search, the best configuration, the history of
every evaluation, and export() for the ROS 2 parameter file and manifest of phri tune.)doc")
      .def_property_readonly("termination",
                             [](const TuningResult& r) { return ToString(r.summary.termination); })
      .def_property_readonly("message", [](const TuningResult& r) { return r.summary.message; })
      .def_property_readonly("usable", [](const TuningResult& r) { return r.summary.usable(); })
      .def_property_readonly("evaluations",
                             [](const TuningResult& r) { return r.summary.evaluations; })
      .def_property_readonly("best_id", [](const TuningResult& r) { return r.summary.best_id; })
      .def_property_readonly("best_config",
                             [](const TuningResult& r) { return r.summary.best_config; })
      .def_property_readonly("best", [](const TuningResult& r) { return Cost(r.summary.best); })
      .def_property_readonly("baseline",
                             [](const TuningResult& r) { return Cost(r.summary.baseline); })
      .def_property_readonly("baseline_config",
                             [](const TuningResult& r) { return r.session->baseline(); })
      .def_property_readonly(
          "free_keys",
          [](const TuningResult& r) { return r.session->problem().space().FreeKeys(); })
      .def_property_readonly("run_labels",
                             [](const TuningResult& r) {
                               std::vector<std::string> labels;
                               for (const auto& run : r.session->bank().runs) {
                                 labels.push_back(run.label);
                               }
                               return labels;
                             })
      .def_property_readonly("stages",
                             [](const TuningResult& r) {
                               py::list stages;
                               for (const tuning::StageSummary& s : r.summary.stages) {
                                 py::dict d;
                                 d["label"] = s.label;
                                 d["algorithm"] = s.algorithm;
                                 d["result"] = s.result;
                                 d["message"] = s.message;
                                 d["evaluations"] = s.evaluations;
                                 d["best_objective"] = s.best_objective;
                                 d["time_s"] = s.time_s;
                                 stages.append(std::move(d));
                               }
                               return stages;
                             })
      .def_property_readonly(
          "history",
          [](const TuningResult& r) {
            py::list history;
            for (const tuning::EvaluationRecord& e : r.summary.history) {
              py::dict d;
              d["id"] = e.id;
              d["stage"] = e.stage;
              d["x"] = py::array_t<double>(e.x.size(), e.x.data());
              d["objective"] = e.objective;
              d["total"] = e.cost.total;
              d["comfort"] = e.cost.comfort;
              d["error"] = e.cost.error;
              d["feasible"] = e.cost.ok && e.cost.feasible;
              d["replayed"] = e.replayed;
              history.append(std::move(d));
            }
            return history;
          },
          "Every evaluation: id, stage, x (log-space decision vector), objective, total, "
          "comfort, error, feasible, replayed.")
      .def(
          "config_at",
          [](const TuningResult& r, int id) {
            return r.session->problem().ConfigAt(Record(r, id).x);
          },
          py::arg("id"), "The configuration of evaluation `id`.")
      .def(
          "cost_at", [](const TuningResult& r, int id) { return Cost(Record(r, id).cost); },
          py::arg("id"))
      .def("report", [](const TuningResult& r) { return r.summary.FullReport(); })
      .def("brief", [](const TuningResult& r) { return r.summary.BriefReport(); })
      .def(
          "validate",
          [](const TuningResult& r) {
            if (!r.session->has_validation()) {
              throw py::value_error("the spec's validation bank is off (validation.runs: 0)");
            }
            if (!r.summary.usable()) throw py::value_error("the search has no usable candidate");
            tuning::ValidationResult v;
            {
              py::gil_scoped_release release;
              v = r.session->Validate(r.summary.history);
            }
            return Json(tuning::ValidationJson(v));
          },
          "The search's best candidates and Pareto points re-scored on the validation bank, and "
          "the pick (as phri tune picks the point it exports).")
      .def(
          "certify",
          [](const TuningResult& r, std::optional<int> id, int runs, std::uint64_t seed) {
            const tuning::EvaluationRecord& record = Record(r, id ? *id : r.summary.best_id);
            tuning::CertificationOptions options;
            options.runs = runs;
            options.seed = seed;
            const ControllerConfig config = r.session->problem().ConfigAt(record.x);
            tuning::CertificationOutcome c;
            {
              py::gil_scoped_release release;
              c = InputBoundary([&] { return r.session->Certify(config, options); });
            }
            return Json(r.session->CertificationSummary(c, ""));
          },
          py::arg("id") = py::none(), py::arg("runs") = tuning::CertificationOptions{}.runs,
          py::arg("seed") = tuning::CertificationOptions{}.seed,
          "Evaluation `id` (default: the best) and the paper's gains on the certification bank, "
          "as phri certify: ratios with 95 % intervals, safety figures, constraints, verdict.")
      .def(
          "export",
          [](const TuningResult& r, const std::string& controller_file,
             const std::string& manifest_file, std::optional<int> pick, bool held_out,
             int certify_runs, std::uint64_t certify_seed, bool allow_uncertified) {
            tuning::ExportInput in;
            in.profile = r.session->profile();
            in.spec = &r.session->spec();
            in.problem = &r.session->problem();
            in.summary = &r.summary;
            in.chosen_id = pick ? *pick : r.summary.best_id;
            in.identification = r.session->identification();
            const tuning::EvaluationRecord& record =
                InputBoundary([&]() -> decltype(auto) { return tuning::ChosenRecord(in); });
            if (!record.cost.ok || !record.cost.feasible) {
              throw py::value_error("evaluation #" + std::to_string(record.id) +
                                    " is not feasible (" + record.cost.message +
                                    "); nothing exported");
            }
            const ControllerConfig chosen = r.session->problem().ConfigAt(record.x);
            tuning::CertificationOptions options;
            options.runs = certify_runs;
            options.seed = certify_seed;
            tuning::CertificationOutcome certification;
            {
              py::gil_scoped_release release;
              certification = InputBoundary([&] { return r.session->Certify(chosen, options); });
              if (held_out && r.session->has_held_out()) {
                in.held_out = r.session->CompareHeldOut(chosen);
                in.held_out_labels = r.session->HeldOutLabels();
              }
            }
            // The export gate, as phri tune's: gains that do not certify are not written.
            if (!certification.result.certified() && !allow_uncertified) {
              std::string failures;
              for (const std::string& f : certification.result.failures) failures += "; " + f;
              throw py::value_error("evaluation #" + std::to_string(record.id) +
                                    " does not certify on " +
                                    std::to_string(certification.bank.runs.size()) +
                                    " runs nobody tuned for" + failures +
                                    "; nothing exported (allow_uncertified=True exports it marked "
                                    "\"certified\": false)");
            }
            in.certification_json = r.session->CertificationSummary(certification, controller_file);
            tuning::ExportTuningResult(in, controller_file, manifest_file);
          },
          py::arg("controller_file"), py::arg("manifest_file"), py::arg("pick") = py::none(),
          py::arg("held_out") = true, py::arg("certify_runs") = tuning::CertificationOptions{}.runs,
          py::arg("certify_seed") = tuning::CertificationOptions{}.seed,
          py::arg("allow_uncertified") = false,
          "Writes the chosen gains (ROS 2 YAML, or JSON by extension) and the manifest, as "
          "phri tune does: only when they certify on certify_runs runs nobody tuned for (else "
          "ValueError and nothing written, unless allow_uncertified, which writes them with "
          "\"certified\": false in the manifest); held_out also simulates the spec's held-out "
          "bank for the manifest.")
      .def("__repr__", [](const TuningResult& r) {
        return "<phri.TuningResult " + r.summary.BriefReport() + ">";
      });

  m.def("tuning_profile_names", &tuning::ProfileNames,
        "Names of the shipped tuning profiles (share/tuning/profiles).");

  m.def(
      "_tune",
      [](const std::string& profile, const std::string& spec, const std::string& robot,
         const std::string& report, std::optional<std::uint64_t> seed,
         std::optional<int> max_evaluations, std::optional<int> threads,
         const std::function<void(py::dict)>& progress, const std::string& checkpoint) {
        tuning::TuningSessionOptions so;
        so.profile = profile;
        so.spec_file = spec;
        so.robot_file = robot;
        so.report_file = report;
        so.seed = seed;
        so.max_evaluations = max_evaluations;
        so.threads = threads;
        if (max_evaluations && *max_evaluations <= 0) {
          throw py::value_error("max_evaluations: expected a positive number");
        }
        auto result = std::make_shared<TuningResult>();
        // Loading the banks and simulating the baseline take a while; the constructor has no
        // hook, so Ctrl-C there is acted on when it returns.
        result->session = InputBoundary([&] {
          py::gil_scoped_release release;
          return std::make_shared<tuning::TuningSession>(so);
        });

        tuning::TunerOptions options = result->session->MakeTunerOptions();
        options.checkpoint_path = checkpoint;
        std::atomic<bool> stop{false};
        std::optional<py::error_already_set> raised;
        options.stop_requested = &stop;
        options.progress = [&](const tuning::TuningProgress& p) {
          py::gil_scoped_acquire acquire;
          if (raised) return;
          try {
            if (progress) progress(Progress(p));
            if (PyErr_CheckSignals() != 0) throw py::error_already_set();
          } catch (py::error_already_set& e) {
            raised.emplace(std::move(e));
            stop = true;
          }
        };
        {
          py::gil_scoped_release release;
          result->summary = tuning::Tune(result->session->problem(), options);
        }
        if (raised) {
          raised->restore();
          throw py::error_already_set();
        }
        if (result->summary.termination == tuning::TuningTermination::kInvalidInput ||
            result->summary.termination == tuning::TuningTermination::kResumeMismatch) {
          throw py::value_error(result->summary.message);
        }
        if (result->summary.termination == tuning::TuningTermination::kFault) {
          throw std::runtime_error(result->summary.message);
        }
        return result;
      },
      py::arg("profile"), py::arg("spec"), py::arg("robot"), py::arg("report"), py::arg("seed"),
      py::arg("max_evaluations"), py::arg("threads"), py::arg("progress"), py::arg("checkpoint"));
}

}  // namespace phri::python

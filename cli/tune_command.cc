// phri tune: NLopt finds M_h, D_h and the gains for a user profile, over closed-loop simulations,
// and exports them as a ROS 2 parameter file plus a JSON manifest (docs/tuning-method.md).
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "commands.h"
#include "config_source.h"
#include "output_paths.h"
#include "phri/tuning/certification.h"
#include "phri/tuning/checkpoint.h"
#include "phri/tuning/distributed.h"
#include "phri/tuning/export.h"
#include "phri/tuning/pareto.h"
#include "phri/tuning/session.h"
#include "phri/tuning/tuner.h"
#include "phri/tuning/validation.h"
#include "phri/util/atomic_file.h"
#include "phri/util/number_format.h"

namespace phri::cli {
namespace {

// Set by the SIGINT handler; a signal handler can only reach static storage.
std::atomic<bool> g_stop_requested{false};

extern "C" void OnInterrupt(int) { g_stop_requested.store(true); }

// Installs OnInterrupt for SIGINT while alive; a second Ctrl-C during the final writes is
// ignored rather than killing the program half-way.
class InterruptGuard {
 public:
  InterruptGuard() {
    g_stop_requested = false;
    struct sigaction action {};
    action.sa_handler = &OnInterrupt;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &previous_);
  }
  ~InterruptGuard() { sigaction(SIGINT, &previous_, nullptr); }
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  struct sigaction previous_ {};
};

struct TuneOptions {
  std::string robot;
  std::string report;
  std::string profile;
  std::string spec;
  std::optional<std::uint64_t> seed;
  std::optional<int> max_evals;
  std::optional<int> threads;
  std::string resume;
  std::string checkpoint_dir;
  std::optional<int> pick;
  std::string pareto;
  std::string out;
  std::string node = kConfigNodeName;
  std::string manifest;
  bool no_progress = false;
  bool progress = false;
  int certify_runs = tuning::CertificationOptions{}.runs;
  std::uint64_t certify_seed = tuning::CertificationOptions{}.seed;
  bool allow_uncertified = false;
};

std::string Clock(double seconds) {
  if (!(seconds >= 0.0)) return "?";
  const long s = static_cast<long>(seconds + 0.5);
  char buffer[32];
  if (s >= 3600) {
    std::snprintf(buffer, sizeof buffer, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%ld:%02ld", s / 60, s % 60);
  }
  return buffer;
}

// One progress line: redrawn in place on a terminal, one line per evaluation otherwise
// (--progress into a log file).
void PrintProgress(const tuning::TuningProgress& p, bool terminal) {
  char line[256];
  std::snprintf(line, sizeof line,
                "%stune [%s %d/%d]%s eval %d/%d  best J %.4f%s  elapsed %s  left ~%s%s",
                terminal ? "\r\033[K" : "", p.stage_label.c_str(), p.stage + 1, p.num_stages,
                p.replaying ? " (replay)" : "", p.evaluations, p.max_evaluations, p.best_total,
                p.best_feasible ? "" : " (infeasible)", Clock(p.elapsed_s).c_str(),
                Clock(p.remaining_s).c_str(), terminal ? "" : "\n");
  std::fputs(line, stderr);
  std::fflush(stderr);
}

void PrintComparison(const char* title, const tuning::CostBreakdown& baseline,
                     const tuning::CostBreakdown& tuned) {
  // Four significant digits: these lines are read by people (the manifest and the report keep
  // the exact values).
  std::cout << title << ": comfort " << FormatReported(baseline.comfort) << " -> "
            << FormatReported(tuned.comfort) << ", error " << FormatReported(baseline.error)
            << " -> " << FormatReported(tuned.error) << ", J " << FormatReported(baseline.total)
            << " -> " << FormatReported(tuned.total) << " ("
            << (tuned.feasible ? "feasible" : "infeasible: " + tuned.message) << ")"
            << (baseline.feasible ? "" : "; the paper's J includes the infeasibility penalty")
            << "\n";
}

// The export gate: the chosen point is certified (phri/tuning/certification.h) on a bank disjoint
// from the tuning and held-out banks; the verdict and statistics go into the manifest. A point
// that does not certify is not exported (exit 1) unless --allow-uncertified.
void Certify(const TuneOptions& o, const tuning::TuningSession& session,
             const ControllerConfig& chosen, const std::string& dir, tuning::ExportInput* in) {
  tuning::CertificationOptions options;
  options.runs = o.certify_runs;
  options.seed = o.certify_seed;
  const tuning::CertificationOutcome c = session.Certify(chosen, options);
  const tuning::CertificationBank& bank = c.bank;
  const tuning::CertificationResult& result = c.result;
  in->certification_json = session.CertificationSummary(c, o.out);

  std::cout << "certification (" << bank.runs.size() << " runs, seed " << bank.seed
            << "), chosen / paper: comfort " << tuning::FormatInterval(result.ratios.comfort)
            << ", error " << tuning::FormatInterval(result.ratios.error) << ": "
            << (result.certified() ? "certified" : "not certified") << "\n";
  if (result.certified()) return;
  for (const std::string& f : result.failures) {
    std::cerr << "phri: tune: certification not met: " << f << "\n";
  }
  if (o.allow_uncertified) {
    std::cerr << "phri: tune: exporting the uncertified point (--allow-uncertified); the manifest "
                 "says \"certified\": false\n";
    return;
  }
  std::cerr << "phri: error: evaluation #" << in->chosen_id
            << " does not certify; nothing exported (--allow-uncertified exports it marked "
               "uncertified). The checkpoint is in "
            << dir << "\n";
  throw CLI::RuntimeError(1);
}

void Run(const TuneOptions& o) {
  CheckOutputPaths({{"--out", o.out}, {"--manifest", o.manifest}, {"--pareto", o.pareto}});
  tuning::TuningSessionOptions so;
  so.profile = o.profile;
  so.spec_file = o.spec;
  so.robot_file = o.robot;
  so.report_file = o.report;
  so.seed = o.seed;
  so.max_evaluations = o.max_evals;
  so.threads = o.threads;
  so.node = o.node;
  tuning::TuningSession session(so);
  const tuning::TuningProblem& problem = session.problem();
  std::cout << "profile " << session.profile() << ": " << session.bank().runs.size()
            << " runs per candidate, " << problem.space().num_free() << " free variables, "
            << session.threads() << " threads" << RanksNote() << "\n";
  std::cout << "paper gains on the bank: "
            << (problem.baseline().feasible ? "feasible"
                                            : "infeasible (" + problem.baseline().message + ")")
            << "\n";
  for (const std::string& note : problem.cost_model().notes())
    std::cout << "note: " << note << "\n";
  for (const std::string& note : session.identification().notes)
    std::cout << "note: " << note << "\n";

  // Checkpoint directory: --resume DIR, else --checkpoint DIR, else <out>.tuning/.
  std::string dir = !o.resume.empty() ? o.resume : o.checkpoint_dir;
  if (dir.empty()) dir = (std::filesystem::path(o.out).replace_extension("").string() + ".tuning");
  ThrowIfFailed(tuning::RunOnRoot([&] { std::filesystem::create_directories(dir); }));
  const std::string checkpoint_file = (std::filesystem::path(dir) / "checkpoint.json").string();

  tuning::TunerOptions options = session.MakeTunerOptions();
  for (const tuning::StageOptions& stage : options.stages) {
    // Each rank would read its own clock and stop at a different evaluation.
    if (stage.max_time_s > 0.0 && tuning::CurrentRunExecutor().size() > 1) {
      throw std::invalid_argument("stage " + stage.label +
                                  ": max_time_s makes the end depend on the clock, which MPI "
                                  "ranks do not share; give an evaluation budget instead");
    }
  }
  options.checkpoint_path = checkpoint_file;
  if (!o.resume.empty()) {
    const tuning::Checkpoint c = tuning::LoadCheckpoint(checkpoint_file);
    options.resume_history = c.evaluations;
    options.resume_fingerprint = c.fingerprint;
    std::cout << "resuming from " << checkpoint_file << " (" << c.evaluations.size()
              << " evaluations, " << c.termination << ")\n";
  }
  const bool terminal = isatty(STDERR_FILENO) != 0;
  const bool interactive = o.progress || (!o.no_progress && terminal);
  if (interactive) {
    options.progress = [terminal](const tuning::TuningProgress& p) { PrintProgress(p, terminal); };
  }

  tuning::TuningSummary summary;
  {
    InterruptGuard guard;
    options.stop_requested = &g_stop_requested;
    summary = tuning::Tune(problem, options);
  }
  if (interactive && terminal) std::fputs("\n", stderr);  // end the redrawn line
  std::cout << summary.FullReport() << "\n";
  if (summary.termination == tuning::TuningTermination::kResumeMismatch ||
      summary.termination == tuning::TuningTermination::kInvalidInput) {
    throw std::runtime_error(summary.message);
  }
  if (summary.termination == tuning::TuningTermination::kFault) {
    throw std::runtime_error(summary.message + "; nothing exported. The checkpoint in " + dir +
                             " holds the evaluations before it: continue with --resume " + dir);
  }

  // The pick: the search's best candidates re-scored on the validation bank (validation.h),
  // unless --pick names one or Ctrl-C asked to stop (the best point on the tuning bank then).
  const bool interrupted = summary.termination == tuning::TuningTermination::kInterrupted;
  int chosen = o.pick ? *o.pick : summary.best_id;
  std::optional<tuning::ValidationResult> validation;
  if (!o.pick && !interrupted && session.has_validation() && summary.usable()) {
    validation = session.Validate(summary.history);
    if (validation->pick >= 0) chosen = validation->pick;
    std::cout << tuning::ValidationText(*validation, summary.best_id);
  }
  const std::string pareto_file =
      !o.pareto.empty() ? o.pareto : (std::filesystem::path(dir) / "pareto.csv").string();
  ThrowIfFailed(tuning::RunOnRoot([&] {
    WriteFileAtomically(pareto_file, tuning::ParetoCsv(summary.history, problem.space(), chosen));
  }));
  std::cout << "Pareto front (comfort vs error, " << tuning::ParetoFront(summary.history).size()
            << " points, chosen #" << chosen << " marked): " << pareto_file << "\n";

  tuning::ExportInput in;
  in.profile = session.profile();
  in.node = o.node;
  in.spec = &session.spec();
  in.problem = &problem;
  in.summary = &summary;
  in.chosen_id = chosen;
  in.identification = session.identification();
  if (validation) in.validation_json = tuning::ValidationJson(*validation);
  const tuning::EvaluationRecord& record = tuning::ChosenRecord(in);
  PrintComparison("tuning bank, paper -> chosen", problem.baseline(), record.cost);
  if (session.has_held_out() && record.cost.ok) {
    in.held_out = session.CompareHeldOut(problem.ConfigAt(record.x));
    in.held_out_labels = session.HeldOutLabels();
    PrintComparison("held-out bank, paper -> chosen", in.held_out->baseline,
                    in.held_out->candidate);
  }
  if (!record.cost.ok || !record.cost.feasible) {
    std::cerr << "phri: error: evaluation #" << record.id << " is not feasible ("
              << record.cost.message << "); nothing exported. The checkpoint is in " << dir << "\n";
    throw CLI::RuntimeError(2);
  }
  if (session.has_validation() && !interrupted) {
    const std::vector<tuning::SensitivityRow> rows = session.SensitivityAt(record.x);
    in.sensitivity_json = tuning::SensitivityJson(rows);
    std::cout << tuning::SensitivityText(rows);
  }
  Certify(o, session, problem.ConfigAt(record.x), dir, &in);
  ThrowIfFailed(tuning::RunOnRoot([&] { tuning::ExportTuningResult(in, o.out, o.manifest); }));
  std::cout << "controller: " << o.out << "\nmanifest: " << o.manifest << "\n";
  if (summary.termination == tuning::TuningTermination::kInterrupted) {
    std::cerr << "phri: interrupted: the best point so far was exported; continue with\n"
              << "  phri tune ... --resume " << dir << "\n";
    throw CLI::RuntimeError(130);
  }
}

}  // namespace

void RegisterTuneCommand(CLI::App& app) {
  auto o = std::make_shared<TuneOptions>();
  CLI::App* cmd = app.add_subcommand(
      "tune",
      "Tune M_h, D_h and the controller gains for a user profile: NLopt over closed-loop "
      "simulations of a bank of scenarios and simulated people, costs normalised by the paper's "
      "gains. Exports a ROS 2 parameter file for the node --node and a JSON manifest.");
  cmd->add_option("--robot", o->robot,
                  "Robot configuration (e.g. from `phri identify --out robot.yaml`): its φ and "
                  "limits are kept; a sidecar <stem>.report.json gives fit % and the covariance. "
                  "Default: the paper's Pioneer 3AT");
  cmd->add_option("--identification-report", o->report,
                  "Identification report JSON (default: <robot stem>.report.json if present)");
  cmd->add_option("--profile", o->profile,
                  "User profile: healthy, elderly, visually_impaired, load_carrying "
                  "(share/tuning/profiles) or a profile YAML file");
  cmd->add_option("--spec", o->spec,
                  "Tuning spec YAML applied over the profile (share/tuning/default.yaml shows "
                  "every key)");
  cmd->add_option("--seed", o->seed, "Optimiser seed (overrides the spec)");
  cmd->add_option("--max-evals", o->max_evals,
                  "Total evaluation budget, split over the spec's stages")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--threads", o->threads,
                  "Simulation threads (the result does not depend on it; default: the spec's, "
                  "0 = one per core)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--checkpoint", o->checkpoint_dir,
                  "Directory for checkpoint.json and pareto.csv (default: <out>.tuning)");
  cmd->add_option("--resume", o->resume,
                  "Resume the run checkpointed in DIR (same robot, profile, spec and seed): gives "
                  "the result of an uninterrupted run");
  cmd->add_option("--pick", o->pick,
                  "Export this evaluation id (a row of pareto.csv) instead of the best; use with "
                  "--resume DIR to pick from a finished run without re-simulating");
  cmd->add_option("--pareto", o->pareto, "Pareto CSV (default: <checkpoint dir>/pareto.csv)");
  cmd->add_option("--out", o->out, "Controller parameter file to write (ROS 2 YAML, or .json)")
      ->required();
  cmd->add_option("--manifest", o->manifest, "Manifest JSON to write")->required();
  AddNodeOption(cmd, &o->node, "--robot is read for and --out is written for");
  cmd->add_option("--certify-runs", o->certify_runs,
                  "Runs of the certification bank the chosen point must pass before it is "
                  "exported (as phri certify --runs)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--certify-seed", o->certify_seed, "Seed of the certification bank")
      ->capture_default_str();
  cmd->add_flag("--allow-uncertified", o->allow_uncertified,
                "Export the chosen point even when it does not certify; the manifest then says "
                "\"certified\": false");
  cmd->add_flag("--no-progress", o->no_progress, "No progress line on stderr");
  cmd->add_flag("--progress", o->progress,
                "Progress on stderr even when it is not a terminal (one line per evaluation)")
      ->excludes("--no-progress");
  cmd->callback([o] { Run(*o); });
}

}  // namespace phri::cli

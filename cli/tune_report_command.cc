// phri tune-report: tunes every user profile and writes the evidence report docs/tuning.md
// (cost terms at the paper's and the tuned gains, on the tuning bank and on held-out scenarios
// and people; whether each profile's targets are met).
#include <chrono>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "output_paths.h"
#include "phri/tuning/certification.h"
#include "phri/tuning/distributed.h"
#include "phri/tuning/report.h"
#include "phri/tuning/session.h"
#include "phri/util/atomic_file.h"

namespace phri::cli {
namespace {

struct TuneReportOptions {
  std::vector<std::string> profiles = {"healthy", "elderly", "visually_impaired", "load_carrying"};
  std::string robot;
  std::optional<int> max_evals;
  std::optional<int> threads;
  std::optional<std::uint64_t> seed;
  std::string out = "docs/tuning.md";
  int certify_runs = tuning::CertificationOptions{}.runs;
  std::uint64_t certify_seed = tuning::CertificationOptions{}.seed;
};

void Run(const TuneReportOptions& o) {
  std::vector<tuning::ProfileReport> reports;
  for (const std::string& profile : o.profiles) {
    const auto start = std::chrono::steady_clock::now();
    tuning::TuningSessionOptions so;
    so.profile = profile;
    so.robot_file = o.robot;
    so.max_evaluations = o.max_evals;
    so.threads = o.threads;
    so.seed = o.seed;
    tuning::TuningSession session(so);
    tuning::ProfileReport r;
    r.profile = session.profile();
    r.description = session.spec().description;
    r.spec = session.spec();
    r.summary = tuning::Tune(session.problem(), session.MakeTunerOptions());
    for (const tuning::RunSpec& run : session.bank().runs) r.bank_labels.push_back(run.label);
    r.tuning_best_id = r.summary.best_id;
    const std::string brief = r.summary.BriefReport();  // the search's own best
    if (session.has_validation() && r.summary.usable()) {
      // The report describes the point `phri tune` exports: the validation pick.
      r.validation = session.Validate(r.summary.history);
      if (r.validation->pick >= 0) {
        const tuning::EvaluationRecord& picked =
            r.summary.history[static_cast<std::size_t>(r.validation->pick)];
        r.summary.best_id = picked.id;
        r.summary.best = picked.cost;
        r.summary.best_x = picked.x;
        r.summary.best_config = session.problem().ConfigAt(picked.x);
      }
      r.sensitivity = session.SensitivityAt(r.summary.best_x);
    }
    if (r.summary.best_id >= 0 && session.has_held_out()) {
      r.held_out = session.CompareHeldOut(r.summary.best_config);
      r.held_out_labels = session.HeldOutLabels();
    }
    for (const tuning::DecisionVariable& v : session.problem().space().variables()) {
      r.variables.push_back({v.key, tuning::FindField(v.key)->unit,
                             tuning::GetField(session.baseline(), v.key),
                             tuning::GetField(r.summary.best_config, v.key), v.fixed});
    }
    if (r.summary.best_id >= 0 && o.certify_runs > 0) {
      tuning::CertificationOptions certify;
      certify.runs = o.certify_runs;
      certify.seed = o.certify_seed;
      r.certification = session.Certify(r.summary.best_config, certify);
    }
    r.run_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cout << profile << ": " << brief << "\n";
    if (r.validation && r.validation->pick >= 0) {
      std::cout << "  exported: #" << r.validation->pick << ", the validation pick\n";
    }
    if (r.certification) {
      std::cout << "  test bank (" << r.certification->bank.runs.size() << " runs): "
                << (r.certification->result.certified() ? "certified" : "not certified") << "\n";
    }
    for (const tuning::TargetCheck& c : tuning::CheckTargets(r)) {
      std::cout << "  " << (c.met ? "met    " : "NOT met") << "  " << c.text << ": " << c.detail
                << "\n";
    }
    reports.push_back(std::move(r));
  }
  std::ostringstream command;
  command << "phri tune-report";
  if (!o.robot.empty()) command << " --robot " << o.robot;
  if (o.max_evals) command << " --max-evals " << *o.max_evals;
  if (o.seed) command << " --seed " << *o.seed;
  if (o.certify_runs != tuning::CertificationOptions{}.runs) {
    command << " --certify-runs " << o.certify_runs;
  }
  if (o.certify_seed != tuning::CertificationOptions{}.seed) {
    command << " --certify-seed " << o.certify_seed;
  }
  command << " --out " << o.out;
  const std::string markdown = tuning::TuningReportMarkdown(reports, command.str());
  ThrowIfFailed(tuning::RunOnRoot([&] { WriteFileAtomically(o.out, markdown); }));
  std::cout << "report: " << o.out << "\n";
}

}  // namespace

void RegisterTuneReportCommand(CLI::App& app) {
  auto o = std::make_shared<TuneReportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "tune-report",
      "Tune each user profile and write the evidence report (docs/tuning.md): cost terms at the "
      "paper's and the tuned gains on the tuning bank, on held-out scenarios and people and on "
      "the test (certification) bank, and the profiles' targets on the test bank.");
  cmd->add_option("--profiles", o->profiles, "Profiles to tune (names or files)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--robot", o->robot, "Robot configuration (default: the paper's Pioneer 3AT)");
  cmd->add_option("--max-evals", o->max_evals, "Total budget per profile (default: the spec's)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--threads", o->threads, "Simulation threads (0 = one per core)");
  cmd->add_option("--seed", o->seed, "Optimiser seed (default: the spec's)");
  cmd->add_option("--out", o->out, "Markdown file to write")->capture_default_str();
  cmd->add_option("--certify-runs", o->certify_runs,
                  "Runs of the test bank each exported point is certified on, as `phri tune` "
                  "does before it exports (0 = none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--certify-seed", o->certify_seed, "Seed of the test bank")
      ->capture_default_str();
  cmd->callback([o] { Run(*o); });
}

}  // namespace phri::cli

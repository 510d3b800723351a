// phri certify: a controller file against the paper's gains on a bank of runs nobody tuned for
// (phri/tuning/certification.h, docs/tuning-method.md, "Certification").
//
// Exit status: 0 every constraint of the profile holds; 1 one does not (each named on stderr and
// in the report); 2 bad input, or the certification could not be carried out. The report files
// are written together at the end, atomically, and not at all when the status is 2.
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "commands.h"
#include "config_source.h"
#include "output_paths.h"
#include "phri/config/config_io.h"
#include "phri/tuning/certification.h"
#include "phri/tuning/distributed.h"
#include "phri/tuning/export.h"
#include "phri/tuning/session.h"
#include "phri/util/atomic_file.h"
#include "phri/util/number_format.h"

namespace phri::cli {
namespace {

struct CertifyOptions {
  ConfigSource source;
  std::string identification_report;
  std::string profile;
  std::string spec;
  int runs = tuning::CertificationOptions{}.runs;
  std::uint64_t seed = tuning::CertificationOptions{}.seed;
  int threads = 0;
  std::string report;
  std::string markdown;
};

// Everything up to the written files; returns whether the controller is certified. Throws on bad
// input.
bool Run(const CertifyOptions& o) {
  if (o.source.file.empty() && o.source.preset.empty()) {
    throw std::invalid_argument(
        "--config FILE is required (the controller file to certify; or --preset NAME)");
  }
  if (o.profile.empty()) {
    throw std::invalid_argument(
        "--profile is required (healthy, elderly, visually_impaired, load_carrying or a file)");
  }
  if (o.report.empty()) throw std::invalid_argument("--report FILE is required");
  CheckOutputPaths({{"--report", o.report}, {"--markdown", o.markdown}});

  const tuning::TuningSpec spec = tuning::LoadTuningSpec(o.profile, o.spec);
  std::string error;
  if (!spec.IsValid(&error)) throw tuning::SpecError("tuning spec: " + error);
  const ControllerConfig candidate = o.source.Resolve();
  if (!ValidateConfig(candidate, &error)) {
    throw std::invalid_argument((o.source.file.empty() ? "--preset" : o.source.file) + ": " +
                                error);
  }
  const ControllerConfig paper = tuning::PaperBaseline(candidate, spec);

  tuning::IdentificationInfo identification;
  if (!o.source.file.empty()) {
    identification = tuning::ReadIdentification(o.source.file, o.identification_report);
  } else if (!o.identification_report.empty()) {
    throw std::invalid_argument("--identification-report " + o.identification_report +
                                ": describes a robot file, so it needs --config FILE");
  }

  tuning::CertificationOptions options;
  options.runs = o.runs;
  options.seed = o.seed;
  options.threads = o.threads;
  Footprint footprint;
  footprint.length = candidate.monitor.footprint_length;
  footprint.width = candidate.monitor.footprint_width;
  footprint.offset = candidate.monitor.footprint_offset;
  const tuning::CertificationBank bank = tuning::MakeCertificationBank(
      spec, candidate.robot, identification.covariance, footprint, options);
  const int threads = o.threads > 0
                          ? o.threads
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::cout << "certify: " << bank.runs.size() << " runs (seed " << bank.seed << "), profile "
            << o.profile << ", " << threads << " threads" << RanksNote() << "\n";
  tuning::BankEvaluator evaluator(bank.simulation->runs,
                                  tuning::SimulationEvaluatorFactory(bank.simulation), threads);
  const tuning::CertificationResult result =
      tuning::Certify(evaluator, paper, candidate, spec.cost, options.bootstrap);

  tuning::CertificationReportInput in;
  in.profile = o.profile;
  in.spec_sources = spec.sources;
  in.config_file = o.source.file;
  in.config_sha256 = identification.robot_sha256;
  in.identification_report = identification.report_file;
  in.bank = &bank;
  in.result = &result;
  in.cost = &spec.cost;
  in.bootstrap = options.bootstrap;
  in.notes = identification.notes;
  for (const std::string& overlay : o.source.overlays) {
    in.notes.push_back("overlay applied over the controller file: " + overlay);
  }
  std::vector<FileContent> files = {{o.report, tuning::CertificationReportJson(in)}};
  if (!o.markdown.empty()) files.push_back({o.markdown, tuning::CertificationReportMarkdown(in)});
  ThrowIfFailed(tuning::RunOnRoot([&] { WriteFilesAtomically(files); }));

  const tuning::PairedRatios& r = result.ratios;
  auto line = [](const char* name, const tuning::RatioInterval& t) {
    std::cout << "  " << name << " " << tuning::FormatInterval(t) << "\n";
  };
  std::cout << "ratios to the paper's gains (95 % paired bootstrap interval, " << r.resamples
            << " resamples):\n";
  line("comfort C", r.comfort);
  line("error E  ", r.error);
  line("total J  ", r.total);
  const auto n = std::to_string(bank.runs.size());
  std::cout << "collisions: paper " << result.paper.collision_runs << ", controller "
            << result.candidate.collision_runs << " of " << n << "; goals reached: paper "
            << result.paper.goals_reached << ", controller " << result.candidate.goals_reached
            << " of " << n << "; min clearance " << FormatReported(result.candidate.min_clearance_m)
            << " m\n";
  std::cout << "report: " << o.report << (o.markdown.empty() ? "" : ", " + o.markdown) << "\n";
  if (result.certified()) {
    std::cout << "certified: every constraint of profile " << o.profile << " holds\n";
    return true;
  }
  for (const std::string& f : result.failures) std::cerr << "phri: certify: not met: " << f << "\n";
  std::cerr << "phri: certify: not certified (" << result.failures.size() << " failure(s))\n";
  return false;
}

}  // namespace

void RegisterCertifyCommand(CLI::App& app) {
  auto o = std::make_shared<CertifyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "certify",
      "Certify a controller file for a user profile: run it and the paper's gains on a bank of\n"
      "runs disjoint from the profile's tuning bank (generated scenes of every family, other\n"
      "people, plant and latency variants), report each cost term as a ratio to the paper's\n"
      "gains with a 95 % paired bootstrap interval, the safety figures, and which of the\n"
      "profile's constraints hold. Exit 0: all hold; 1: one does not; 2: bad input.\n\n"
      "Example:\n"
      "  phri certify --config tuned.yaml --profile elderly --report cert.json --markdown cert.md");
  AddConfigSourceOptions(cmd, &o->source);
  cmd->add_option("--identification-report", o->identification_report,
                  "Identification report JSON giving the φ covariance (default: <config "
                  "stem>.report.json next to --config, if present)");
  cmd->add_option("--profile", o->profile,
                  "User profile: healthy, elderly, visually_impaired, load_carrying "
                  "(share/tuning/profiles) or a profile YAML file");
  cmd->add_option("--spec", o->spec, "Tuning spec YAML applied over the profile (as phri tune)");
  cmd->add_option("--runs", o->runs, "Runs in the certification bank")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--seed", o->seed, "Seed of the certification bank")->capture_default_str();
  cmd->add_option("--threads", o->threads,
                  "Simulation threads (the report does not depend on it; 0 = one per core)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--report", o->report, "Report JSON to write");
  cmd->add_option("--markdown", o->markdown, "Report markdown to write");
  cmd->callback([o] {
    bool certified = false;
    try {
      certified = Run(*o);
    } catch (const std::exception& e) {
      std::cerr << "phri: error: " << e.what() << "\n";
      throw CLI::RuntimeError(2);
    }
    if (!certified) throw CLI::RuntimeError(1);
  });
}

}  // namespace phri::cli

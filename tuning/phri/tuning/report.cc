#include "phri/tuning/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "phri/util/number_format.h"
#include "phri/version.h"

namespace phri::tuning {
namespace {

// A value the tables show, "–" when it is not finite.
std::string Fixed(double v, int digits = 3) { return FormatFixed(v, digits, "–", "–"); }

std::string Percent(double ratio) {
  if (!std::isfinite(ratio)) return "–";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%+.1f %%", 100.0 * (ratio - 1.0));
  return buffer;
}

std::string Feasibility(const CostBreakdown& b) {
  if (!b.ok) return "failed: " + b.message;
  if (b.feasible) return "feasible";
  return "infeasible: " + b.message;
}

// The two terms of a group with the largest ratio to the baseline, e.g. "ise_u ×2.23, iae_u
// ×1.13": the reason a group cost went up.
std::string WorstTerms(const CostBreakdown& b, bool comfort) {
  int first = -1, second = -1;
  for (int i = 0; i < kNumTerms; ++i) {
    if (IsComfortTerm(i) != comfort) continue;
    const double v = b.normalised[static_cast<std::size_t>(i)];
    if (first < 0 || v > b.normalised[static_cast<std::size_t>(first)]) {
      second = first;
      first = i;
    } else if (second < 0 || v > b.normalised[static_cast<std::size_t>(second)]) {
      second = i;
    }
  }
  std::string out;
  for (int i : {first, second}) {
    if (i < 0) continue;
    if (!out.empty()) out += ", ";
    out += std::string(TermName(i)) + " ×" + Fixed(b.normalised[static_cast<std::size_t>(i)], 2);
  }
  return out;
}

std::string Interval(const RatioInterval& r) { return FormatInterval(r, 3); }

// The two terms of a group with the largest ratio on the test bank, e.g. "ise_u ×1.31, iae_u
// ×1.12".
std::string WorstRatios(const PairedRatios& q, bool comfort) {
  std::vector<int> terms;
  for (int i = 0; i < kNumTerms; ++i) {
    if (IsComfortTerm(i) == comfort && std::isfinite(q.terms[static_cast<std::size_t>(i)].ratio)) {
      terms.push_back(i);
    }
  }
  std::sort(terms.begin(), terms.end(), [&](int a, int b) {
    return q.terms[static_cast<std::size_t>(a)].ratio > q.terms[static_cast<std::size_t>(b)].ratio;
  });
  std::string out;
  for (std::size_t k = 0; k < terms.size() && k < 2; ++k) {
    out += (k ? ", " : "") + std::string(TermName(terms[k])) + " ×" +
           FormatSignificant(q.terms[static_cast<std::size_t>(terms[k])].ratio, 3);
  }
  return out;
}

// The test bank's section: the certification of the exported point against the paper's gains.
std::string TestBankMarkdown(const CertificationOutcome& c) {
  const CertificationResult& r = c.result;
  const CertificationBank& bank = c.bank;
  std::ostringstream md;
  md << "Test bank (the export gate's certification, never used for a decision): "
     << bank.runs.size()
     << " runs over the generated scenario families, people sampled with their own seed, "
     << (bank.phi_from_covariance ? "plants drawn from the identification covariance, "
                                  : "the identified plant, ")
     << "payload factors";
  for (double f : bank.payload_factors) md << " ×" << FormatSignificant(f, 3);
  md << ", 0–1 sample of controller latency (seed " << bank.seed << "; " << r.ratios.resamples
     << " paired bootstrap resamples). Verdict: "
     << (r.certified() ? "**certified**" : "**not certified**");
  for (std::size_t i = 0; i < r.failures.size(); ++i) md << (i ? "; " : " — ") << r.failures[i];
  md << ".\n\n";
  md << "| on the test bank | paper | tuned | tuned / paper [95 %] |\n|---|---|---|---|\n";
  for (int i = 0; i < kNumTerms; ++i) {
    const auto k = static_cast<std::size_t>(i);
    md << "| " << TermName(i) << (IsComfortTerm(i) ? " (C)" : " (E)") << " [" << TermUnit(i)
       << "] | " << FormatReported(r.paper.cost.raw[k], "–") << " | "
       << FormatReported(r.candidate.cost.raw[k], "–") << " | " << Interval(r.ratios.terms[k])
       << " |\n";
  }
  md << "| **comfort C** | 1 | " << Fixed(r.ratios.comfort.ratio) << " | "
     << Interval(r.ratios.comfort) << " |\n";
  md << "| **error E** | 1 | " << Fixed(r.ratios.error.ratio) << " | " << Interval(r.ratios.error)
     << " |\n";
  md << "| collisions (runs) | " << r.paper.collision_runs << " | " << r.candidate.collision_runs
     << " | |\n";
  md << "| goals reached (runs) | " << r.paper.goals_reached << " | " << r.candidate.goals_reached
     << " | |\n";
  md << "| min clearance [m] | " << Fixed(r.paper.min_clearance_m) << " | "
     << Fixed(r.candidate.min_clearance_m) << " | |\n";
  md << "| monitor limited, worst run [%] | " << Fixed(100.0 * r.paper.monitor_limited_fraction, 1)
     << " | " << Fixed(100.0 * r.candidate.monitor_limited_fraction, 1) << " | |\n";
  md << "| monitor limited beyond the paper's, worst run [%] | 0 | "
     << Fixed(100.0 * r.candidate.cost.monitor_excess, 1) << " | |\n\n";
  return md.str();
}

}  // namespace

std::vector<TargetCheck> CheckTestBankTargets(const std::string& profile,
                                              const CertificationOutcome& certification,
                                              const CostOptions& cost) {
  const CertificationResult& c = certification.result;
  const PairedRatios& q = c.ratios;
  const CertifiedController& paper = c.paper;
  const CertifiedController& tuned = c.candidate;
  const bool ran = q.pairs > 0;
  std::vector<TargetCheck> checks;
  // A group cost's target: the ratio at most `limit`, and when `high` is finite also the upper
  // end of its interval below `high`.
  auto ratio_target = [&](const char* name, const RatioInterval& r, bool comfort, double limit,
                          double high, const std::string& where) {
    TargetCheck t;
    t.text =
        std::string(name) + " ≤ " + FormatSignificant(limit, 3) +
        (std::isfinite(high) ? " with the interval's upper end below " + FormatSignificant(high, 3)
                             : std::string()) +
        where;
    t.met = ran && r.ratio <= limit && (!std::isfinite(high) || r.high < high);
    t.detail = std::string(comfort ? "C" : "E") + " = " + Interval(r);
    if (!t.met && std::isfinite(r.ratio)) {
      if (r.ratio > limit) {
        t.detail += ", " + FormatSignificant(r.ratio - limit, 2) + " above the target";
      } else if (std::isfinite(high) && !(r.high < high)) {
        t.detail += ", its upper end " + FormatSignificant(r.high - high, 2) + " above " +
                    FormatSignificant(high, 3);
      }
      t.detail += " (largest ratios: " + WorstRatios(q, comfort) + ")";
    }
    return t;
  };
  const double inf = std::numeric_limits<double>::infinity();
  // Every profile.
  checks.push_back(
      {"no collision in any run", ran && tuned.collision_runs == 0,
       std::to_string(tuned.collision_runs) + " of " + std::to_string(tuned.runs.size()) +
           " runs collided (paper's gains: " + std::to_string(paper.collision_runs) + ")"});
  checks.push_back({"goals reached at least as often as with the paper's gains",
                    ran && tuned.goals_reached >= paper.goals_reached,
                    std::to_string(tuned.goals_reached) + " against " +
                        std::to_string(paper.goals_reached) + " of " +
                        std::to_string(tuned.runs.size())});
  if (profile == "healthy") {
    checks.push_back(ratio_target("error E", q.error, false, 0.90, 1.0, ""));
    checks.push_back(ratio_target("comfort C", q.comfort, true, 1.05, inf, ""));
  } else if (profile == "elderly") {
    checks.push_back(ratio_target("comfort C", q.comfort, true, 0.80, 0.90, ""));
    checks.push_back(ratio_target("error E", q.error, false, 1.10, inf, ""));
  } else if (profile == "visually_impaired") {
    const double margin = ControllerConfig{}.monitor.margin;
    checks.push_back({"clearance never below twice the default margin (" +
                          FormatSignificant(2.0 * margin, 3) + " m)",
                      ran && tuned.min_clearance_m >= 2.0 * margin,
                      "minimum clearance " + FormatSignificant(tuned.min_clearance_m, 3) +
                          " m (paper's gains: " + FormatSignificant(paper.min_clearance_m, 3) +
                          " m)"});
    checks.push_back(ratio_target("comfort C", q.comfort, true, 1.0, inf, ""));
    checks.push_back(ratio_target("error E", q.error, false, 1.05, inf, ""));
  } else if (profile == "load_carrying") {
    for (double factor : {1.5, 2.5}) {
      const std::string where = " on the runs at payload ×" + FormatSignificant(factor, 2);
      const std::optional<PairedRatios> p = PairedRatiosOf(
          certification, cost,
          [factor](const CertificationRun& run) { return run.payload_factor == factor; });
      if (!p) {
        checks.push_back({"error E ≤ 0.85" + where, false, "the test bank has no such run"});
        continue;
      }
      TargetCheck t = ratio_target("error E", p->error, false, 0.85, inf, where);
      t.detail += " over " + std::to_string(p->pairs) + " runs";
      checks.push_back(std::move(t));
    }
    checks.push_back(ratio_target("comfort C", q.comfort, true, 1.0, inf, ""));
  } else {
    return {};
  }
  return checks;
}

std::vector<TargetCheck> CheckTargets(const ProfileReport& r) {
  if (!r.certification) return {};
  return CheckTestBankTargets(r.profile, *r.certification, r.spec.cost);
}

std::string TuningReportMarkdown(const std::vector<ProfileReport>& reports,
                                 const std::string& command) {
  std::ostringstream md;
  md << "# Tuning: paper gains vs tuned gains, per user profile\n\n";
  md << "Generated by `" << command << "` (phri " << kVersion << ", git " << kGitCommit
     << "). Do not edit by hand: re-run the command (or `scripts/make-tuning-report`).\n\n";
  md << "Each profile (`share/tuning/profiles/<name>.yaml`, over `share/tuning/default.yaml`) is "
        "tuned with NLopt (a global DIRECT-L stage, then a BOBYQA polish, in log space) on its "
        "tuning bank: closed-loop simulations (`phri simulate`) of scenarios × simulated people "
        "with fixed seeds. Every term is divided by its value at the paper's gains on the same "
        "bank, so the paper scores 1 everywhere; C is the weighted mean of the comfort terms, E of "
        "the error terms, J = s·C + (1 − s)·E with the profile's comfort share s. The tuned gains "
        "are the search's candidate with the lowest J on the validation bank (generated scenes "
        "and people disjoint from every other bank; a paper's J far above 1 on a bank where its "
        "gains are infeasible is the infeasibility penalty, not an improvement). They "
        "are then run, unchanged, on the held-out bank: scenarios the optimiser never saw and "
        "people sampled with another seed (no nominal profile), normalised by the paper's gains "
        "on that bank. Ratios below 1 are improvements. Method, cost terms, constraints and file "
        "formats: [tuning-method.md](tuning-method.md).\n\n";

  md << "## Summary\n\n";
  md << "| profile | evaluations | C bank | E bank | J bank | C held-out | E held-out | "
        "feasible (bank / held-out) | C test [95 %] | E test [95 %] | certified | targets |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const ProfileReport& r : reports) {
    const CostBreakdown& b = r.summary.best;
    const auto checks = CheckTargets(r);
    int met = 0;
    for (const auto& c : checks) met += c.met ? 1 : 0;
    md << "| " << r.profile << " | " << r.summary.evaluations << " | " << Fixed(b.comfort) << " | "
       << Fixed(b.error) << " | " << Fixed(b.total) << " | "
       << (r.held_out ? Fixed(r.held_out->candidate.comfort) : "–") << " | "
       << (r.held_out ? Fixed(r.held_out->candidate.error) : "–") << " | "
       << (b.feasible ? "yes" : "no") << " / "
       << (r.held_out ? (r.held_out->candidate.feasible ? "yes" : "no") : "–") << " | "
       << (r.certification ? Interval(r.certification->result.ratios.comfort) : "–") << " | "
       << (r.certification ? Interval(r.certification->result.ratios.error) : "–") << " | "
       << (r.certification ? (r.certification->result.certified() ? "yes" : "no") : "–") << " | "
       << (checks.empty() ? "none set"
                          : std::to_string(met) + " of " + std::to_string(checks.size()) + " met")
       << " |\n";
  }
  md << "\n";

  for (const ProfileReport& r : reports) {
    const CostBreakdown& base = r.summary.baseline;
    const CostBreakdown& best = r.summary.best;
    md << "## " << r.profile << "\n\n";
    if (!r.description.empty()) md << r.description << ".\n\n";
    md << "Comfort share s = " << FormatShortest(r.spec.cost.weights.comfort_share)
       << ", aggregation " << ToString(r.spec.cost.aggregation.mode) << ". Tuning bank ("
       << r.bank_labels.size() << " runs): ";
    for (std::size_t i = 0; i < r.bank_labels.size(); ++i) {
      md << (i ? ", " : "") << "`" << r.bank_labels[i] << "`";
    }
    md << ". Held-out bank (" << r.held_out_labels.size() << " runs): ";
    for (std::size_t i = 0; i < r.held_out_labels.size(); ++i) {
      md << (i ? ", " : "") << "`" << r.held_out_labels[i] << "`";
    }
    md << ".\n\n";
    md << "Search: " << ToString(r.summary.termination);
    for (const StageSummary& s : r.summary.stages) {
      md << "; " << s.label << " (" << s.algorithm << ") " << s.evaluations << " evaluations, "
         << s.result;
    }
    md << "; " << r.summary.failed_evaluations << " failed and " << r.summary.infeasible_evaluations
       << " infeasible candidates; " << Fixed(r.run_time_s, 0) << " s (seed " << r.summary.seed
       << ").\n\n";

    md << "| term | unit | paper (bank) | tuned (bank) | ratio | paper (held-out) | tuned "
          "(held-out) | ratio |\n";
    md << "|---|---|---|---|---|---|---|---|\n";
    for (int i = 0; i < kNumTerms; ++i) {
      const auto k = static_cast<std::size_t>(i);
      md << "| " << TermName(i) << (IsComfortTerm(i) ? " (C)" : " (E)") << " | " << TermUnit(i)
         << " | " << FormatReported(base.raw[k], "–") << " | " << FormatReported(best.raw[k], "–")
         << " | " << Fixed(best.normalised[k]) << " | ";
      if (r.held_out) {
        md << FormatReported(r.held_out->baseline.raw[k], "–") << " | "
           << FormatReported(r.held_out->candidate.raw[k], "–") << " | "
           << Fixed(r.held_out->candidate.normalised[k]) << " |\n";
      } else {
        md << "– | – | – |\n";
      }
    }
    auto group = [&](const char* name, double b, double t, double hb, double ht) {
      md << "| **" << name << "** | | " << Fixed(b) << " | " << Fixed(t) << " | " << Percent(t / b)
         << " | ";
      if (r.held_out) {
        md << Fixed(hb) << " | " << Fixed(ht) << " | " << Percent(ht / hb) << " |\n";
      } else {
        md << "– | – | – |\n";
      }
    };
    const CostBreakdown hb = r.held_out ? r.held_out->baseline : CostBreakdown{};
    const CostBreakdown ht = r.held_out ? r.held_out->candidate : CostBreakdown{};
    group("comfort C", base.comfort, best.comfort, hb.comfort, ht.comfort);
    group("error E", base.error, best.error, hb.error, ht.error);
    md << "| collisions (runs) | | " << base.collision_runs << " | " << best.collision_runs
       << " | | " << (r.held_out ? std::to_string(hb.collision_runs) : "–") << " | "
       << (r.held_out ? std::to_string(ht.collision_runs) : "–") << " | |\n";
    md << "| goal missed (runs) | | " << base.goal_missed_runs << " | " << best.goal_missed_runs
       << " | | " << (r.held_out ? std::to_string(hb.goal_missed_runs) : "–") << " | "
       << (r.held_out ? std::to_string(ht.goal_missed_runs) : "–") << " | |\n";
    md << "| min clearance | m | " << Fixed(base.min_clearance_m) << " | "
       << Fixed(best.min_clearance_m) << " | | " << (r.held_out ? Fixed(hb.min_clearance_m) : "–")
       << " | " << (r.held_out ? Fixed(ht.min_clearance_m) : "–") << " | |\n";
    md << "| monitor limited (worst run) | % | " << Fixed(100.0 * base.monitor_limited_fraction, 1)
       << " | " << Fixed(100.0 * best.monitor_limited_fraction, 1) << " | | "
       << (r.held_out ? Fixed(100.0 * hb.monitor_limited_fraction, 1) : "–") << " | "
       << (r.held_out ? Fixed(100.0 * ht.monitor_limited_fraction, 1) : "–") << " | |\n";
    md << "| max speed | m/s | " << Fixed(base.max_speed) << " | " << Fixed(best.max_speed)
       << " | | " << (r.held_out ? Fixed(hb.max_speed) : "–") << " | "
       << (r.held_out ? Fixed(ht.max_speed) : "–") << " | |\n";
    md << "| \\|δ_ρ\\| (95th pct.) vs q_ρ tanh(k_N) | m/s | " << Fixed(base.tracking_error_u)
       << " | " << Fixed(best.tracking_error_u) << " | | "
       << (r.held_out ? Fixed(hb.tracking_error_u) : "–") << " | "
       << (r.held_out ? Fixed(ht.tracking_error_u) : "–") << " | |\n\n";
    md << "Paper gains on the tuning bank: " << Feasibility(base)
       << ". Tuned: " << Feasibility(best) << ".";
    if (r.held_out) {
      md << " Held-out: paper " << Feasibility(hb) << ", tuned " << Feasibility(ht) << ".";
    }
    md << " Largest ratios (tuned / paper) — tuning bank: comfort " << WorstTerms(best, true)
       << "; error " << WorstTerms(best, false);
    if (r.held_out) {
      md << "; held-out: comfort " << WorstTerms(ht, true) << "; error " << WorstTerms(ht, false);
    }
    md << ". (A ratio is relative to the paper's value on the same bank: a term that is small "
          "there, such as the jerk of a straight run, shows large ratios for small absolute "
          "changes.)\n\n";

    // The gains that moved most (in log space): where to look when a held-out term got worse.
    std::vector<const ProfileReport::Variable*> moved;
    for (const ProfileReport::Variable& v : r.variables) {
      if (!v.fixed && v.paper > 0.0 && v.tuned > 0.0) moved.push_back(&v);
    }
    std::sort(moved.begin(), moved.end(), [](const auto* a, const auto* b) {
      return std::abs(std::log(a->tuned / a->paper)) > std::abs(std::log(b->tuned / b->paper));
    });
    if (!moved.empty()) {
      md << "Largest changes of the gains: ";
      for (std::size_t i = 0; i < moved.size() && i < 4; ++i) {
        md << (i ? ", " : "") << "`" << moved[i]->key << "` ×"
           << Fixed(moved[i]->tuned / moved[i]->paper, 2);
      }
      md << ".\n\n";
    }
    if (r.validation) {
      const ValidationResult& v = *r.validation;
      md << "Validation pick: " << v.candidates.size() << " candidates (the best by the tuning "
         << "bank's J and the Pareto points) re-scored on the validation bank (" << v.runs
         << " generated runs, seed " << v.seed << "); exported #" << v.pick;
      for (const ValidatedCandidate& c : v.candidates) {
        if (c.id != v.pick) continue;
        md << ", validation J " << Fixed(c.validation.total) << " (C "
           << Fixed(c.validation.comfort) << ", E " << Fixed(c.validation.error)
           << (c.validation.feasible ? ")"
                                     : "; infeasible there: " + c.validation.message +
                                           ", as every candidate: the least violation)");
      }
      md << (v.pick == r.tuning_best_id
                 ? ", which is also the best on the tuning bank"
                 : ", not the tuning bank's best #" + std::to_string(r.tuning_best_id))
         << ".\n\n";
    }
    if (!r.sensitivity.empty()) {
      md << "Sensitivity of the exported point on the validation bank (each free variable ÷ 1.1 "
            "and × 1.1 within its bounds, the others fixed; the slopes are d ln C / d ln x and "
            "d ln E / d ln x: 1 means 1 % more cost per 1 % more gain):\n\n"
         << SensitivityMarkdown(r.sensitivity) << "\n";
    }
    md << "| variable | unit | paper | tuned |\n|---|---|---|---|\n";
    for (const ProfileReport::Variable& v : r.variables) {
      if (v.fixed) continue;
      md << "| `" << v.key << "` | " << v.unit << " | " << FormatReported(v.paper, "–") << " | "
         << FormatReported(v.tuned, "–") << " |\n";
    }
    md << "\n";

    if (r.certification) md << TestBankMarkdown(*r.certification);
    const auto checks = CheckTargets(r);
    if (checks.empty()) {
      md << "Targets: none are set for this profile; the numbers above are the "
            "evidence.\n\n";
    } else {
      md << "Targets, on the test bank against the paper's gains on the same runs (a missed one "
            "says by how much, and which terms weigh most):\n\n";
      for (const TargetCheck& c : checks) {
        md << "- " << (c.met ? "**met**" : "**NOT met**") << " — " << c.text << ": " << c.detail
           << "\n";
      }
      md << "\n";
    }
  }
  return md.str();
}

}  // namespace phri::tuning

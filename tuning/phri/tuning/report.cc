#include "phri/tuning/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "phri/util/number_format.h"
#include "phri/version.h"

namespace phri::tuning {
namespace {

std::string Fixed(double v, int digits = 3) {
  if (!std::isfinite(v)) return "–";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

std::string General(double v) {
  if (!std::isfinite(v)) return "–";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.4g", v);
  return buffer;
}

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

}  // namespace

std::vector<TargetCheck> CheckTargets(const ProfileReport& r) {
  std::vector<TargetCheck> checks;
  const CostBreakdown& best = r.summary.best;
  const bool have_held_out = r.held_out.has_value();
  auto held_out_improvement = [&](bool comfort) {
    TargetCheck t;
    const char* what = comfort ? "comfort" : "error";
    t.text = std::string("held-out ") + what + " improvement ≥ half the in-bank one";
    if (!have_held_out) {
      t.detail = "no held-out bank";
      return t;
    }
    const double in_bank = 1.0 - (comfort ? best.comfort : best.error);
    const CostBreakdown& h = r.held_out->candidate;
    const double out = 1.0 - (comfort ? h.comfort : h.error);
    t.met = in_bank > 0.0 && out >= 0.5 * in_bank && h.ok;
    t.detail = std::string("in bank ") + Fixed(100.0 * in_bank, 1) + " %, held out " +
               Fixed(100.0 * out, 1) + " %";
    if (!t.met && in_bank <= 0.0) t.detail += " (no in-bank improvement to keep)";
    if (h.ok && !h.feasible) t.detail += "; held-out constraints: " + h.message;
    return t;
  };
  if (r.profile == "elderly") {
    checks.push_back({"comfort cost down ≥ 20 % (C ≤ 0.80) on the tuning bank",
                      best.ok && best.comfort <= 0.8, "C = " + Fixed(best.comfort)});
    const int collisions =
        best.collision_runs + (have_held_out ? r.held_out->candidate.collision_runs : 0);
    checks.push_back({"no collision (tuning and held-out banks)", best.ok && collisions == 0,
                      std::to_string(collisions) + " colliding runs"});
    const double monitor =
        std::max(best.monitor_limited_fraction,
                 have_held_out ? r.held_out->candidate.monitor_limited_fraction : 0.0);
    checks.push_back(
        {"the collision monitor limits under a quarter of every run (tuning and "
         "held-out banks): the gains do not lean on it",
         best.ok && monitor < 0.25, "worst run " + Fixed(100.0 * monitor, 1) + " %"});
    checks.push_back({"error cost at most 10 % worse (E ≤ 1.10) on the tuning bank",
                      best.ok && best.error <= 1.1,
                      "E = " + Fixed(best.error) + " (largest: " + WorstTerms(best, false) + ")"});
    checks.push_back(held_out_improvement(true));
    checks.push_back(
        {"(stricter reading) error cost at most 10 % worse on the held-out bank too",
         have_held_out && r.held_out->candidate.ok && r.held_out->candidate.error <= 1.1,
         have_held_out ? "E = " + Fixed(r.held_out->candidate.error) +
                             " (largest: " + WorstTerms(r.held_out->candidate, false) + ")"
                       : "no held-out"});
  } else if (r.profile == "healthy") {
    checks.push_back({"error cost down (E < 1) on the tuning bank", best.ok && best.error < 1.0,
                      "E = " + Fixed(best.error)});
    checks.push_back({"comfort at most 10 % worse (C ≤ 1.10) on the tuning bank",
                      best.ok && best.comfort <= 1.1,
                      "C = " + Fixed(best.comfort) + " (largest: " + WorstTerms(best, true) + ")"});
    checks.push_back(held_out_improvement(false));
    checks.push_back(
        {"(stricter reading) comfort at most 10 % worse on the held-out bank too",
         have_held_out && r.held_out->candidate.ok && r.held_out->candidate.comfort <= 1.1,
         have_held_out ? "C = " + Fixed(r.held_out->candidate.comfort) +
                             " (largest: " + WorstTerms(r.held_out->candidate, true) + ")"
                       : "no held-out"});
  }
  return checks;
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
        "feasible (bank / held-out) | targets |\n";
  md << "|---|---|---|---|---|---|---|---|---|\n";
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
         << " | " << General(base.raw[k]) << " | " << General(best.raw[k]) << " | "
         << Fixed(best.normalised[k]) << " | ";
      if (r.held_out) {
        md << General(r.held_out->baseline.raw[k]) << " | " << General(r.held_out->candidate.raw[k])
           << " | " << Fixed(r.held_out->candidate.normalised[k]) << " |\n";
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
      md << "| `" << v.key << "` | " << v.unit << " | " << General(v.paper) << " | "
         << General(v.tuned) << " |\n";
    }
    md << "\n";

    const auto checks = CheckTargets(r);
    if (checks.empty()) {
      md << "Targets: none are set for this profile; the numbers above are the "
            "evidence.\n\n";
    } else {
      md << "Targets:\n\n";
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

#include "phri/tuning/sim_evaluator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "phri/model/kinematic_controller.h"
#include "phri/sim/random.h"
#include "phri/util/share_path.h"

namespace phri::tuning {
namespace {

std::uint64_t Mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

class SimulationRunEvaluator : public RunEvaluator {
 public:
  explicit SimulationRunEvaluator(std::shared_ptr<const SimulationBank> bank)
      : bank_(std::move(bank)), simulators_(bank_->scenarios.size() * bank_->plants.size()) {}

  RunMetrics Evaluate(const ControllerConfig& config, const RunSpec& run) override {
    const std::size_t s = static_cast<std::size_t>(run.scenario);
    const std::size_t p = static_cast<std::size_t>(run.plant_variant);
    std::unique_ptr<Simulator>& simulator = simulators_[s * bank_->plants.size() + p];
    if (!simulator) {
      Scenario scenario = bank_->scenarios[s];
      if (p > 0) scenario.plant_params = bank_->plants[p].phi;
      simulator = std::make_unique<Simulator>(std::move(scenario));
    }
    SimulationOptions options = bank_->options;
    options.seed = run.seed;
    options.command_delay_samples = run.command_delay_samples;
    const SimulationSummary summary = simulator->Run(
        config, bank_->run_operators[static_cast<std::size_t>(run.index)], options, &log_);
    const Scenario& scenario = simulator->scenario();
    const double limit = options.duration > 0.0 ? options.duration : scenario.duration;
    return MetricsFromSimulation(summary, &log_, limit, scenario.person_start_time);
  }

 private:
  std::shared_ptr<const SimulationBank> bank_;
  std::vector<std::unique_ptr<Simulator>> simulators_;  // per (scenario, plant), lazily
  SimulationLog log_;                                   // reused across runs
};

}  // namespace

std::uint64_t CombineSeed(std::uint64_t seed, std::initializer_list<std::uint64_t> parts) {
  std::uint64_t h = Mix(seed);
  for (std::uint64_t p : parts) h = Mix(h ^ (p + 0x632BE59BD9B4E019ull));
  return h;
}

const PersonCorrelation& SampledPersonCorrelation() {
  // In log space, in the order of kSampledPersonParameters. Assumed, after what studies of older
  // adults report: gait speed correlates moderately with grip and leg strength (r ≈ 0.3–0.5) and
  // slower walkers react more slowly; push and pull come from the same arms; a person who pushes
  // harder for a speed deficit also pushes harder ahead of it. The bar-angle gain is independent.
  static const PersonCorrelation kCorrelation = {{
      // speed  gain   ffwd   push   pull   react  heading
      {1.0, 0.2, 0.2, 0.4, 0.4, -0.3, 0.0},    // preferred_speed
      {0.2, 1.0, 0.5, 0.3, 0.3, 0.0, 0.0},     // speed_gain
      {0.2, 0.5, 1.0, 0.3, 0.3, 0.0, 0.0},     // feedforward
      {0.4, 0.3, 0.3, 1.0, 0.7, -0.2, 0.0},    // push_strength
      {0.4, 0.3, 0.3, 0.7, 1.0, -0.2, 0.0},    // pull_strength
      {-0.3, 0.0, 0.0, -0.2, -0.2, 1.0, 0.0},  // reaction_time
      {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0},     // heading_gain
  }};
  return kCorrelation;
}

namespace {

// The lower Cholesky factor L of the correlation (L Lᵀ = R), once.
const PersonCorrelation& CorrelationFactor() {
  static const PersonCorrelation kFactor = [] {
    const PersonCorrelation& r = SampledPersonCorrelation();
    PersonCorrelation l{};
    for (std::size_t i = 0; i < kSampledPersonParameters; ++i) {
      for (std::size_t j = 0; j <= i; ++j) {
        double sum = r[i][j];
        for (std::size_t k = 0; k < j; ++k) sum -= l[i][k] * l[j][k];
        if (i == j) {
          if (!(sum > 0.0))
            throw std::logic_error("the person correlation is not positive definite");
          l[i][i] = std::sqrt(sum);
        } else {
          l[i][j] = sum / l[j][j];
        }
      }
    }
    return l;
  }();
  return kFactor;
}

}  // namespace

OperatorProfile SampleOperator(const OperatorProfile& profile, double spread, std::uint64_t seed,
                               int operator_index, int sample) {
  if (sample == 0 || spread == 0.0) return profile;
  Random rng(CombineSeed(seed, {0x6f70ull, static_cast<std::uint64_t>(operator_index),
                                static_cast<std::uint64_t>(sample)}),
             /*stream=*/21);
  std::array<double, kSampledPersonParameters> g{};
  for (double& v : g) v = rng.Gaussian();
  // z = L g: correlated standard normals, each clipped to ±2.5 (no implausible person).
  const PersonCorrelation& l = CorrelationFactor();
  std::array<double, kSampledPersonParameters> factor{};
  for (std::size_t i = 0; i < kSampledPersonParameters; ++i) {
    double z = 0.0;
    for (std::size_t k = 0; k <= i; ++k) z += l[i][k] * g[k];
    factor[i] = std::exp(spread * std::clamp(z, -2.5, 2.5));
  }
  OperatorProfile p = profile;
  p.preferred_speed *= factor[0];
  p.speed_gain *= factor[1];
  p.feedforward *= factor[2];
  p.push_strength *= factor[3];
  p.pull_strength *= factor[4];
  p.reaction_time *= factor[5];
  p.heading_gain *= factor[6];
  p.name = profile.name + "#" + std::to_string(sample);
  return p;
}

RunMetrics MetricsFromSimulation(const SimulationSummary& summary, const SimulationLog* log,
                                 double time_limit, double person_start_time) {
  RunMetrics m;
  if (summary.termination == Termination::kIntegratorFailure ||
      summary.termination == Termination::kInvalidInput) {
    m.ok = false;
    m.failure = std::string(ToString(summary.termination)) + ": " + summary.message;
    return m;
  }
  m.terms[static_cast<std::size_t>(Term::kRmsForce)] = summary.rms_force_n;
  m.terms[static_cast<std::size_t>(Term::kForceImpulse)] = summary.force_impulse_ns;
  m.terms[static_cast<std::size_t>(Term::kHumanEnergy)] = summary.human_energy_j;
  m.terms[static_cast<std::size_t>(Term::kJerk)] = summary.jerk_cost;
  m.terms[static_cast<std::size_t>(Term::kIseU)] = summary.ise_u;
  m.terms[static_cast<std::size_t>(Term::kIaeU)] = summary.iae_u;
  m.terms[static_cast<std::size_t>(Term::kIseTheta)] = summary.ise_theta;
  m.terms[static_cast<std::size_t>(Term::kIaeTheta)] = summary.iae_theta;
  m.terms[static_cast<std::size_t>(Term::kTimeToGoal)] =
      summary.reached_goal ? summary.duration_s : time_limit;
  m.reached_goal = summary.reached_goal;
  m.collisions = summary.collisions;
  m.min_clearance_m = summary.min_clearance_m;
  m.max_speed = summary.max_speed;
  m.monitor_limited_fraction =
      summary.duration_s > 0.0 ? summary.monitor_limited_s / summary.duration_s : 0.0;
  m.monitor_limited_s = summary.monitor_limited_s;
  m.tracking_error_u = std::numeric_limits<double>::quiet_NaN();
  if (log && log->size() > 0) {
    std::vector<double> deltas;
    deltas.reserve(log->size());
    // Eq. 26 bounds the compensation's tracking of the kinematic reference v_C; while the
    // collision monitor scales the command, the robot follows the monitor, not v_C, and that
    // deliberate gap is not a tracking error.
    const bool have_scale = log->monitor_scale.size() == log->size();
    for (std::size_t k = 0; k < log->size(); ++k) {
      if (log->t[k] < person_start_time) continue;
      if (have_scale && log->monitor_scale[k] < 1.0) continue;
      const double d = std::abs(VelocityTrackingError(log->u_rc[k], log->u[k]));  // eq. 18
      if (std::isfinite(d)) deltas.push_back(d);
    }
    if (!deltas.empty()) {
      const std::size_t i = static_cast<std::size_t>(std::floor(0.95 * (deltas.size() - 1)));
      std::nth_element(deltas.begin(), deltas.begin() + static_cast<std::ptrdiff_t>(i),
                       deltas.end());
      m.tracking_error_u = deltas[i];
    }
  }
  return m;
}

SimulationBank MakeSimulationBank(const BankSpec& spec, const std::vector<PlantVariant>& plants) {
  std::string error;
  if (spec.empty()) throw std::invalid_argument("the bank needs a scenario and an operator");
  if (!spec.IsValid(&error)) throw std::invalid_argument("bank: " + error);
  if (plants.empty()) throw std::invalid_argument("the bank needs at least the nominal plant");
  SimulationBank bank;
  const std::string exe = CurrentExecutablePath();
  for (const std::string& name : spec.scenarios) {
    bank.scenarios.push_back(LoadScenario(ResolveShareFile(name, "scenarios", ".yaml", exe)));
  }
  for (const std::string& name : spec.operators) {
    bank.operators.push_back(
        LoadOperatorProfile(ResolveShareFile(name, "operators", ".yaml", exe)));
  }
  bank.plants = plants;
  bank.options.duration = spec.duration_s;
  for (std::size_t s = 0; s < bank.scenarios.size(); ++s) {
    const bool own_plant = bank.scenarios[s].plant_params.has_value();
    for (std::size_t o = 0; o < bank.operators.size(); ++o) {
      const int first = spec.include_nominal ? 0 : 1;
      for (int k = first; k < first + spec.operator_samples; ++k) {
        const OperatorProfile person = SampleOperator(bank.operators[o], spec.operator_spread,
                                                      spec.seed, static_cast<int>(o), k);
        const std::uint64_t seed = CombineSeed(spec.seed, {s, o, static_cast<std::uint64_t>(k)});
        for (std::size_t p = 0; p < (own_plant ? 1 : plants.size()); ++p) {
          RunSpec run;
          run.index = static_cast<int>(bank.runs.size());
          run.scenario = static_cast<int>(s);
          run.operator_profile = static_cast<int>(o);
          run.operator_sample = k;
          run.plant_variant = static_cast<int>(p);
          run.seed = seed;
          run.label = bank.scenarios[s].name + "/" + person.name +
                      (p > 0 ? "/" + plants[p].label : std::string());
          bank.runs.push_back(run);
          bank.run_operators.push_back(person);
        }
      }
    }
  }
  return bank;
}

double HeaviestPlantLagFactor(const RobotParams& controller_phi, const SimulationBank& bank) {
  const double lag = controller_phi.phi[0] / controller_phi.phi[3];
  double factor = 1.0;
  for (const RunSpec& run : bank.runs) {
    const Scenario& scenario = bank.scenarios[static_cast<std::size_t>(run.scenario)];
    const RobotParams& plant = run.plant_variant > 0
                                   ? bank.plants[static_cast<std::size_t>(run.plant_variant)].phi
                                   : scenario.plant_params.value_or(controller_phi);
    factor = std::max(factor, plant.phi[0] / plant.phi[3] / lag);
  }
  return factor;
}

RunEvaluatorFactory SimulationEvaluatorFactory(std::shared_ptr<const SimulationBank> bank) {
  return [bank] { return std::make_unique<SimulationRunEvaluator>(bank); };
}

}  // namespace phri::tuning

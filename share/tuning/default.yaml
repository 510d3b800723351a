# The tuning spec with every default written out (`phri tune` uses these values for any key a
# profile or --spec file does not set). Copy this file, edit it, and pass it with --spec FILE;
# every key is optional. Format and meaning of each key: docs/tuning-method.md.
name: default
description: the paper's ten gains, equal weights, the paper corridor with a healthy operator

# Decision variables: configuration keys (docs/config.md), searched in log space between lower and
# upper (inside the bounds each field declares). `fixed` holds a variable at `value` (default:
# the paper's value); `start` is where a free one starts (default: the paper's value).
# Default bounds: the paper's value / 5 ... x 5.
variables:
  human.mass:          {lower: 0.02,  upper: 0.5}    # M_h [s]        eq. 1
  human.damping:       {lower: 0.2,   upper: 5.0}    # D_h [1]        eq. 1
  kinematic.k_rho:     {lower: 0.1,   upper: 2.5}    # k_rho [1/s]    eq. 13
  kinematic.q_rho:     {lower: 0.08,  upper: 2.0}    # q_rho [m/s]    eq. 13
  kinematic.k_omega:   {lower: 0.12,  upper: 3.0}    # k_omega [1/s]  eq. 14
  kinematic.q_omega:   {lower: 0.3,   upper: 7.5}    # q_omega [rad/s] eq. 14
  dynamic.q_d[0]:      {lower: 0.16,  upper: 4.0}    # Q_D, u entry   eq. 38
  dynamic.q_d[1]:      {lower: 0.16,  upper: 4.0}    # Q_D, omega entry
  dynamic.k_d[0]:      {lower: 0.56,  upper: 14.0}   # K_D, u entry   eq. 38
  dynamic.k_d[1]:      {lower: 0.36,  upper: 9.0}    # K_D, omega entry
  obstacle.d_l:        {fixed: true, lower: 0.2,   upper: 5.0}     # d_L [m]
  obstacle.sigma_deg:  {fixed: true, lower: 6.0,   upper: 150.0}   # sigma [deg] eq. 7
  obstacle.m_m:        {fixed: true, lower: 0.002, upper: 0.05}    # M_m [s^2]   eq. 8
  obstacle.d_m:        {fixed: true, lower: 0.02,  upper: 0.5}     # D_m [s]     eq. 8
  obstacle.k_m:        {fixed: true, lower: 0.2,   upper: 5.0}     # K_m [1]     eq. 8
  obstacle.d_n:        {fixed: true, lower: 0.1,   upper: 2.5}     # D_N [1]     eq. 4
  obstacle.k_psi:      {fixed: true, lower: 0.2,   upper: 5.0}     # k_psi [rad/s] eq. 5
only_listed_variables: false

# J = comfort_share * C + (1 - comfort_share) * E, where C and E are weighted means of the terms
# below, each divided by its value at the paper's gains (so the paper scores C = E = J = 1).
cost:
  comfort_share: 0.5
  weights:
    rms_force: 1.0       # comfort: RMS push/pull force [N]
    force_impulse: 1.0   # comfort: integral of |f_H| [N s]
    human_energy: 1.0    # comfort: integral of max(0, f_H u_R) [J]
    jerk: 1.0            # comfort: 1/2 integral of (d^3 x / dt^3)^2 [m^2/s^5]
    ise_u: 1.0           # error: integral of u~^2 [m^2/s]
    iae_u: 1.0           # error: integral of |u~| [m]
    ise_theta: 1.0       # error: integral of theta~^2 [rad^2 s]
    iae_theta: 1.0       # error: integral of |theta~| [rad s]
    time_to_goal: 1.0    # error: time to the goal (the limit if missed) [s]
  aggregation: mean      # over the bank's runs: mean | mean_plus_kappa_std | worst_case
  kappa: 1.0

# Hard constraints: a violated one adds a large finite penalty (never NaN).
constraints:
  no_collision: true
  goal_in_time: true
  min_clearance_m: 0.03    # [m] footprint to obstacle, minimum over every run (0 = off)
  max_speed: 0.7           # [m/s] robot speed, maximum over every run (0 = off)
  max_monitor_fraction: 0.0    # largest share of a run the collision monitor may limit (0 = off)
  max_monitor_excess: 0.10     # largest share of a run it may limit beyond what it limits the
                               # paper's gains on the same run (0 = off)
  max_comfort_ratio: 0.0   # epsilon-constraint: C <= this (0 = off)
  max_error_ratio: 0.0     # epsilon-constraint: E <= this (0 = off)
  design_condition: true   # eq. 26: q_rho tanh(k_N) > |delta_rho| (observed tracking error)
  k_n_rho: 1.0
  penalty: 1000.0
  failure_penalty: 1000000.0

# The runs every candidate is scored on: scenarios x operators x operator_samples (sample 0 is
# the profile as written, the others sampled around it) x plant variants. Fixed seeds.
bank:
  scenarios: [paper_corridor]
  operators: [healthy]
  operator_samples: 1
  operator_spread: 0.15
  seed: 1
  duration_s: 0.0          # > 0 overrides each scenario's time limit
  generated_runs: 0        # + runs on generated scenes of every family (people, payloads,
                           # latency drawn as the test bank's, from this seed): 0 = none

# Scenarios and people the optimiser never sees, for the report (empty = none).
held_out:
  scenarios: []
  operators: []
  operator_samples: 1
  seed: 101

# The validation bank: generated scenes (every scenario family), people and plants of its own
# seed, disjoint from the tuning, held-out and certification banks. It picks the exported point
# among the search's best candidates and gives the sensitivity table (runs: 0 = off).
validation:
  runs: 30
  seed: 1

# Robust tuning: plants sampled from the identification covariance (the robot file's sidecar
# report) and payload variants (phi1, phi2 scaled).
robustness:
  enabled: false
  phi_samples: 0
  payload_factors: []
  seed: 7
  covariance_scale: 1.0

optimizer:
  seed: 1
  threads: 0               # 0: one per core (the result does not depend on it)
  checkpoint_every: 1
  # Each stage: label, algorithm (an NLopt name, or DE: the batched population stage),
  # max_evaluations, max_time_s, xtol_rel, ftol_rel, initial_step, population (CRS2, ISRES;
  # DE: candidates per generation, 0 = max(8, 5 x free variables)), differential_weight (DE, 0.6),
  # crossover (DE, 0.9), comfort_share, starts (local stages). E.g. a global stage that
  # evaluates 16 candidates at once: {label: global, algorithm: DE, max_evaluations: 160,
  # population: 16}.
  stages:
    - {label: global, algorithm: GN_DIRECT_L, max_evaluations: 120}
    - {label: local, algorithm: LN_BOBYQA, max_evaluations: 80}

# Extra local stages at other comfort shares, to fill in the Pareto front (empty = none).
pareto:
  comfort_shares: []
  evaluations: 20
  algorithm: LN_BOBYQA

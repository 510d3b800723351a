# Tuned by phri tune 0.1.0 (git d3b308a9db02-dirty) for profile 'scaling'.
# Evaluation #56: comfort 1.0044649722144405, error 0.8278369596191644 (1 = the paper's gains).
# Provenance: m.json
phri_controller:
  ros__parameters:
    sample_time: 0.1
    robot:
      phi1: 0.4072
      phi2: 0.2937
      phi3: -0.0287
      phi4: 0.9979
      phi5: -0.0004
      phi6: 0.9865
    human:
      mass: 0.1785350969920289
      damping: 1.235685154384594
      force_scale: 100.0
    kinematic:
      k_rho: 0.4639417784297847
      q_rho: 0.4
      k_omega: 0.6
      q_omega: 1.5
      rho_limit: 1.0
      anti_windup: true
    dynamic:
      enabled: true
      q_d: [0.8, 0.8]
      k_d: [2.8, 1.8]
    obstacle:
      enabled: true
      gaussian_zone: true
      d_l: 1.0
      sigma_deg: 30.0
      m_m: 0.01
      d_m: 0.1
      k_m: 1.0
      f_n_max: 50.0
      f_t_max: 5.0
      d_n: 0.5
      k_psi: 1.0
      brake_only: true
      full_authority: true
    laser:
      num_beams: 181
      angle_min_deg: 0.0
      angle_max_deg: 180.0
      min_range: 0.02
      max_range: 8.0
      mount_offset: 0.25
    monitor:
      enabled: true
      deceleration: 0.7
      latency: 0.0
      margin: 0.03
      reverse_speed: 0.15
      footprint_length: 0.5
      footprint_width: 0.5
      footprint_offset: 0.0
      memory_scans: 20
      payload_factor: 1.0
      slowdown_clearance: 0.05
      slowdown_distance: 1.0
      slowdown_speed: 0.3
    sensors:
      force_range: 100.0
      bar_angle_range: 1.5708
      stale_timeout: 0.3
      max_speed_reading: 2.0
      max_rate_reading: 6.0
    limits:
      max_linear_speed: 0.7
      max_angular_speed: 2.4435
    filters:
      force:
        alpha: 0.5
        beta: 0.17157287525381
        gamma: 0.00735931288072
      bar_angle:
        alpha: 0.5
        beta: 0.17157287525381
        gamma: 0.00735931288072

# full_strength: a person who pushes with the force sensor's full range and never gives up, for the
# crash attempt (share/scenarios/crash_attempt.yaml) and safety tests. Otherwise like healthy.yaml.
name: full_strength
description: pushes up to 100 N (the force sensor's range) at a wanted 1 m/s, never gives up
preferred_speed: 1.0       # [m/s]
acceleration_time: 2.0     # [s]
speed_gain: 150.0          # [N s/m]
feedforward: 80.0          # [N s/m]
push_strength: 100.0       # [N] the force sensor's range
pull_strength: 40.0        # [N]
reaction_time: 0.1         # [s]
heading_gain: 1.0
max_bar_angle_deg: 60.0
waypoint_radius: 0.6       # [m]
patience: 1000.0           # [s] never gives up
force_noise_std: 0.5       # [N]
bar_angle_noise_std_deg: 0.5

# Operator profile identified by phri identify-person 0.1.0 (git cacce5d58cfd)
# data: /work/main/phri-demo/pipeline/interaction.csv, scenario: open_floor_load, start values: healthy
# force fit 99.97 %, rms residual 0.002 N; not fitted (kept from the start profile): heading_gain, max_bar_angle, waypoint_radius, patience, bar_angle_noise_std
# note: push_strength not identifiable: the person never pushed at full strength (clamp active on 1 samples); reported as the lower bound 25.6743 N (largest push observed 25.4271 N)
# note: pull_strength not identifiable: the person never pulled at full strength (clamp active on 0 samples); reported as the lower bound 7.31817 N (largest pull observed 3.10574 N)
name: elderly_identified
description: "identified from interaction.csv"
preferred_speed: 0.29961671490600633       # [m/s]
acceleration_time: 3.001979267175887     # [s]
speed_gain: 79.9780806162918            # [N s/m]
feedforward: 70.19564130751046           # [N s/m]
push_strength: 25.6743256182266         # [N]
pull_strength: 7.3181661415478425         # [N]
reaction_time: 0.24880454718043504         # [s]
heading_gain: 1
max_bar_angle_deg: 59.99999999999999
waypoint_radius: 0.6       # [m]
patience: 4              # [s]
force_noise_std: 0.0018004812710563883       # [N] the fit's rms residual
bar_angle_noise_std_deg: 0.5

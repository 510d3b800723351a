# elderly: an older adult, weaker and slower, the user the paper's comfort tuning has in mind.
#
# Where the numbers come from (../shared/reference/anchors.md, "Tuning"):
#  - the low end of the reported 0.3-1.0 m/s walking-with-a-cart speeds: 0.3 m/s, reached more
#    slowly (3 s ramp);
#  - weaker: 30 N push, 20 N pull (the low end of the 10-50 N pushes reported for walkers and
#    carts; with the paper's admittance 0.3 m/s needs about 25 N);
#  - slower reactions: 0.25 s lag instead of the 0.1 s of a healthy adult (age-related slowing of
#    simple reaction time), a gentler speed correction and less bar travel;
#  - noisier: 1 N force noise, 1.5 deg bar-angle jitter (tremor);
#  - less patience is not assumed: 4 s like the healthy profile.
# Plausible values, not a fit to a measured person; sample around them for robustness.
name: elderly
description: older adult, weaker and slower
preferred_speed: 0.3       # [m/s]
acceleration_time: 3.0     # [s]
speed_gain: 80.0           # [N s/m]
feedforward: 70.0          # [N s/m]
push_strength: 30.0        # [N]
pull_strength: 20.0        # [N]
reaction_time: 0.25        # [s]
heading_gain: 0.8
max_bar_angle_deg: 45.0
waypoint_radius: 0.6       # [m]
patience: 4.0              # [s]
force_noise_std: 1.0       # [N]
bar_angle_noise_std_deg: 1.5

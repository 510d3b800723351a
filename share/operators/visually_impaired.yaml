# visually_impaired: a sighted-speed adult who cannot see the obstacles and relies on the robot
# (the paper names visually impaired users as a target of the obstacle avoidance). Written for the
# tuning profile share/tuning/profiles/visually_impaired.yaml.
#
# Where the numbers come from (../shared/reference/anchors.md, "Tuning"; plausible values, not a
# fit to a measured person):
#  - a cautious pace, 0.4 m/s, reached more slowly (2.5 s ramp), between the healthy (0.5) and
#    elderly (0.3) profiles;
#  - full strength (the same push and pull as the healthy profile);
#  - a less precise bar: heading gain 0.8 and 2 deg bar-angle jitter (pointing without sight
#    of the goal), a slightly slower reaction (0.15 s);
#  - more patience when the robot stops at an obstacle (6 s): the person trusts the robot.
name: visually_impaired
description: adult who cannot see obstacles; cautious pace, imprecise bar, patient
preferred_speed: 0.4       # [m/s]
acceleration_time: 2.5     # [s]
speed_gain: 120.0          # [N s/m]
feedforward: 80.0          # [N s/m]
push_strength: 60.0        # [N]
pull_strength: 40.0        # [N]
reaction_time: 0.15        # [s]
heading_gain: 0.8
max_bar_angle_deg: 60.0
waypoint_radius: 0.6       # [m]
patience: 6.0              # [s]
force_noise_std: 0.5       # [N]
bar_angle_noise_std_deg: 2.0

# healthy: an adult without motor impairment guiding the robot at a normal walking pace.
#
# Where the numbers come from (../shared/reference/anchors.md, "Tuning"):
#  - walker and cart studies report pushes of about 1-5 kgf (10-50 N) at 0.3-1.0 m/s: this person
#    walks at 0.5 m/s and, with the paper's admittance (D_h = 1 at a 100 N scale), needs about
#    45 N steady push, inside that range; strength 60 N leaves margin for the deliberate push
#    into the obstacle;
#  - reaction delay about 0.1 s (modelled as a first-order lag of 0.1 s);
#  - the speed gain and feedforward are chosen so the steady speed is within 10 % of the wanted
#    speed with the paper's gains: f = 80 u* + 150 (u* - u), u = f / 100 N -> u = 0.92 u*;
#  - noise: 0.5 N force sensor noise and 0.5 deg of bar-angle jitter (hand tremor is well below).
# These are plausible values, not a fit to a measured person; sample around them for robustness.
name: healthy
description: healthy adult, normal walking pace
preferred_speed: 0.5       # [m/s]
acceleration_time: 2.0     # [s] minimum-jerk ramp from rest to the preferred speed (and back)
speed_gain: 150.0          # [N s/m] extra push per m/s the robot is slower than wanted
feedforward: 80.0          # [N s/m] steady push per m/s of wanted speed
push_strength: 60.0        # [N]
pull_strength: 40.0        # [N]
reaction_time: 0.1         # [s]
heading_gain: 1.0          # bar angle per radian of bearing error to the next waypoint
max_bar_angle_deg: 60.0    # travel of the bar
waypoint_radius: 0.6       # [m] a waypoint this close counts as reached
patience: 4.0              # [s] pushing against a blocked robot before taking the detour
force_noise_std: 0.5       # [N]
bar_angle_noise_std_deg: 0.5

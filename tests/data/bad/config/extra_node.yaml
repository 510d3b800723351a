# Bad: another node beside phri_controller.
phri_controller:
  ros__parameters:
    human:
      mass: 0.1
other_node:
  ros__parameters:
    gain: 1.0

phri_controller:
  ros__parameters:
    human.mass: 0.2
    dynamic:
      k_d: [1.5, 2.5]

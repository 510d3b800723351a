# Bad: an integer element in a double array.
phri_controller:
  ros__parameters:
    dynamic:
      q_d: [0.8, 1]

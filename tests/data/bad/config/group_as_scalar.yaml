# Bad: a value where the group human is expected.
phri_controller:
  ros__parameters:
    human: 1.0

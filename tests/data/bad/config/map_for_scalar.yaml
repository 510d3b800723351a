# Bad: a map where a double is expected.
phri_controller:
  ros__parameters:
    human:
      mass:
        value: 0.1

# Bad: a quoted string where a double is expected.
phri_controller:
  ros__parameters:
    human:
      damping: "1.0"

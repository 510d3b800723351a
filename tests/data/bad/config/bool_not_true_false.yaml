# Bad: bools must be true or false.
phri_controller:
  ros__parameters:
    dynamic:
      enabled: yes

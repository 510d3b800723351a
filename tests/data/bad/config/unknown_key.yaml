# Bad: a misspelt key (human.masss).
phri_controller:
  ros__parameters:
    human:
      masss: 0.1

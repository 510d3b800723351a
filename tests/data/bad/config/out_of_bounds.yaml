# Bad: human.damping below its bound [0.01, 100].
phri_controller:
  ros__parameters:
    human:
      damping: -1.5

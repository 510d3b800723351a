# Bad: human.mass given twice (nested and dotted).
phri_controller:
  ros__parameters:
    human:
      mass: 0.1
    human.mass: 0.2

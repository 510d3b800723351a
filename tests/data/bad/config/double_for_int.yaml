# Bad: a double for the integer laser.num_beams.
phri_controller:
  ros__parameters:
    laser:
      num_beams: 181.0

# Bad as a complete file: it holds only sample_time (fine as an overlay).
phri_controller:
  ros__parameters:
    sample_time: 0.1

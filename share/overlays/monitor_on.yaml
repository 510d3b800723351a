# The collision monitor on (e.g. over --preset paper_literal: the paper's equations plus the
# monitor, docs/safety.md).
phri_controller:
  ros__parameters:
    monitor:
      enabled: true

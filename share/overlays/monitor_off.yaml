# The collision monitor off (e.g. over --preset paper: anti-windup and obstacle authority
# alone, docs/safety.md).
phri_controller:
  ros__parameters:
    monitor:
      enabled: false

# Bad: gamma outside the alpha-beta-gamma stability region (< alpha beta / (2 - alpha)).
phri_controller:
  ros__parameters:
    filters:
      force:
        gamma: 0.5

# Yaw friction compensator (unicycle_friction).  Changeable while running.
/**/friction_compensator:
  ros__parameters:
    friction:
      method: baseline              # none | baseline (eq 2.14)
      baseline_c: 1.25              # N m about the yaw axis (eq 2.14, tuned at 4 rad/s, tile, 55 psi)

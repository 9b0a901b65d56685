# Yaw friction compensator (unicycle_friction).  Changeable while running.
/**/friction_compensator:
  ros__parameters:
    friction:
      method: baseline              # none | baseline (eq 2.14)
      baseline_c: 1.25              # N m about the yaw axis (eq 2.14, tuned at 4 rad/s, tile, 55 psi)
      # -- neural network, friction.method nn (eq 3.23-3.27; unicycle_friction.neural_law) --
      nn_weights_file: friction_nn_weights.yaml  # relative to config/; '' = a fresh network from the fields below
      nn_online_learning: true      # one back-propagation step per sample on the eq 3.12 teacher
      nn_learning_rate: 0.05        # delta-rule rate (normalized units)
      nn_prune_threshold: 0.0       # prune weights < this fraction of their layer's largest at start (fig 3.9)
      nn_hidden: 4                  # fresh network only (a weights file carries its own structure)
      nn_inputs: [yaw_rate, wheel_speed]   # fresh network: the two inputs of fig 3.9
      nn_yaw_rate_scale: 0.3        # rad/s, fresh network normalization
      nn_wheel_speed_offset: 3.0    # rad/s
      nn_wheel_speed_scale: 1.5     # rad/s
      nn_torque_gs_scale: 0.3       # N m (yaw motor shaft)
      nn_roll_rate_scale: 0.3       # rad/s
      nn_output_scale: 5.0          # N m about the yaw axis: |F_hat| < this
      nn_seed: 0

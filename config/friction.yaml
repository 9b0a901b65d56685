# Yaw friction compensator (unicycle_friction).  Changeable while running.
/**/friction_compensator:
  ros__parameters:
    friction:
      # Default: MRAC with the turntable dynamics (eq 3.70-3.88), all five fixes below and
      # the fixed turntable model -- the project's extension (the thesis's final design is
      # mrac_yaw with the same switches), chosen by the comparison table, its numbers and
      # the reason: docs/results/chapter3.md#the-default-compensator.
      method: mrac_turntable        # none | baseline (eq 2.14) | nn | mrac_yaw | mrac_lateral | mrac_turntable
      baseline_c: 1.25              # N m about the yaw axis (eq 2.14, tuned at 4 rad/s, tile, 55 psi)
      # Fixed turntable drive-train cancellation under every law (fig 3.6-3.7, eq 3.70):
      # break-away robot.turntable_friction.deadband while stuck, sliding .coulomb and
      # robot.drive.turntable_joint_damping while it turns
      # (docs/thesis.md#chapter-3-friction-and-its-compensation).
      turntable_model: true
      turntable_stick_speed: 0.05   # rad/s, 5 x robot.sensors.tachometer_noise
      # MRAC laws mrac_yaw | mrac_lateral | mrac_turntable (eq 3.37-3.124); the five fixes
      # of ch 3 each a switch.  Gains: tuning evidence in
      # docs/results/chapter3.md#mrac-on-the-plant-tuning.
      mrac:
        # gamma: inside the discrete limit (docs/thesis.md#what-holds-for-the-discrete-mrac)
        gain: 0.5                   # gamma, eq 3.112 (c_hat_dot = -(gamma/I3) e sgn(psidot))
        reset_every: 1              # z, eq 3.97 (0: never reset, fig 3.12)
        bound: true                 # c_hat >= 0 (fig 3.14)
        structure: coulomb          # coulomb (eq 3.107) | papadopoulos (eq 3.108)
        dither: true                # eq 3.114
        dither_a: 0.0               # eq 3.117; must satisfy 1 - beta <= a <= 1 + beta (3.116)
        dither_beta: 1.0            # eq 3.117
        nominal: true               # eq 3.120-3.123: adapt the deviation from xi_nom only
        nominal_coefficient: 5.5    # N m rad/s, xi_nom = 5.5/Omega (eq 3.124)
        min_speed: 1.0              # rad/s, |Omega| floor of 5.5/Omega, psidot/Omega, t1
        gain_k1: 0.5                # papadopoulos: K1_hat gain (eq 3.68)
        gain_k2: 0.5                # papadopoulos: K2_hat gain (eq 3.68)
        initial_k1: 0.0             # N m/rad
        initial_k2: 1.0             # N m (x psidot/Omega)
        footprint_length: 0.04      # m, l_fp (eq 3.3)
        lateral_p33: 0.04           # P33 (eq 3.68); 1/n_t: same gain as mrac_yaw
        lateral_p31: 0.0            # P31 (eq 3.59): 0 = P diagonal (docs/thesis.md)
        lateral_p32: 0.0            # 1/s, P32 (eq 3.59): 0 = P diagonal
        start_from_nominal: true    # c_hat starts at xi_nom(Omega) (bumpless); false: initial_c
        initial_c: 0.0              # N m, the cold start's c_hat
        regressor_dead_band: 0.0    # rad/s, no adaptation while |psidot| <= this (0: off)
        turntable_gain: 0.5         # gamma_2 x I3t (eq 3.87)
        max_estimate: 20.0          # N m: clamp + report as diverging
        pin_report_samples: 18      # ~1 s at the bound -> reported on /diagnostics
      # -- neural network, friction.method nn (eq 3.23-3.27; unicycle_friction.neural_law) --
      nn_weights_file: friction_nn_weights.yaml  # relative to config/; '' = a fresh network from the fields below
      nn_online_learning: true      # one back-propagation step per sample on the eq 3.12 teacher
      nn_learning_rate: 0.05        # delta-rule rate (normalized units); a fresh network needs ~0.3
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

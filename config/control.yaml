# Controller design parameters (ROS 2 params format).  Units, ranges and sources:
# src/unicycle_control/unicycle_control/params.py; design: *_design.py in that package.
/**/longitudinal_controller:
  ros__parameters:
    longitudinal:
      # discrete LQR weights on [v, Omega, thetadot, theta, e] and on the torque (eq 2.3-2.4
      # structure).  Linear model: 1 rad/s step settles in 1.8 s (5 %), 5 % overshoot that
      # creeps back with the slow integrator pole (-0.058 rad/s), peak 0.24 N m; gain margin
      # x0.25 .. x2.8, stable with one extra sample of delay.  Heavier q_wheel_speed/r_torque
      # or q_integrator speed up disturbance rejection but lose the delay margin or overshoot.
      q_lead: 0.0                 # 1/(N m)^2
      q_wheel_speed: 3.0          # 1/(rad/s)^2
      q_pitch_rate: 0.0           # 1/(rad/s)^2
      q_pitch: 1.0                # 1/rad^2
      q_integrator: 0.01          # 1/rad^2
      r_torque: 30.0              # 1/(N m)^2, pitch-motor shaft
      lead_pole: 0.64             # z-plane (eq 2.3; -8.12 rad/s at 18.2 Hz)
      lead_zero: 0.8625           # z-plane (0.64 + 5 x 0.0445, eq 2.3)
      reference_feedforward: true
      integrator_limit: 50.0      # rad, |integral(Omega - Omega_ref)|
      speed_setpoint_min: -5.7    # rad/s (backward, same A/D limit)
      speed_setpoint_max: 5.7     # rad/s (wheel-speed A/D saturation, ch 5)
/**/lateral_controller:
  ros__parameters:
    lateral:
      # thesis_schedule (eq 2.15, inner gains eq 2.6-2.8) | lqr_schedule (fig 4.8 LQR,
      # fitted) | feedback_lti (eq 4.101-4.102 with the Omegadot term) | feedback_linearized
      # (without it, eq 4.115) | lti_lqg (z-space Kalman filter, eq 4.135-4.144)
      law: thesis_schedule
      heading_servo: true         # false: roll regulator only (ch 4 simulations)
      schedule_min_speed: 0.4     # rad/s, measured wheel speed clamped to this range
      schedule_max_speed: 5.7     # rad/s
      design_min_speed: 0.5       # rad/s (LQR design points 0.5-10, ch 2)
      design_max_speed: 10.0      # rad/s
      design_points: 20
      fit_degree: 2               # as eq 2.9-2.10
      q_heading: 1.0              # 1/rad^2
      q_integrator: 0.005         # 1/(rad s)^2
      r_at_design_min: 50.0       # 1/(N m)^2 at 0.5 rad/s ...
      r_at_design_max: 12.5       # ... falling linearly to this at 10 rad/s (ch 4)
      integrator_limit: 30.0      # rad s, |integral(psi - psi_ref)|
      # turntable spin-up management (beyond the thesis): heading reference offset
      # by this gain x the measured turntable speed; 0 = off (see unicycle_control.lateral)
      turntable_speed_gain: 0.0   # rad per rad/s
      # designed law (unicycle_control.turntable_management, off: it costs heading in the
      # 40 s runs): the reference turns at k_i x (turntable speed - hold speed), k_i from
      # the gyro-bias model over the horizon at this quantile (docs/results/long_runs.md)
      turntable_management: false
      turntable_management_allowed_speed: 15.0  # rad/s (= plant.turntable_overspeed_limit)
      turntable_management_fraction: 0.5        # equilibrium <= this x allowed speed
      turntable_management_horizon: 600.0       # s
      turntable_management_hold_speed: 4.0      # rad/s, keeps the joint friction one-signed
      turntable_management_bias_quantile: 0.99  # two-sided
      # chapter 4 inner loop.  LQR weights on [roll rate, roll, yaw rate].  With torque
      # penalty r = 1 these q reproduce the eq 4.104 eigenvalues -3.01 +- 0.088j, -4.125 at
      # 0.5 rad/s exactly (fitted: the thesis does not print its weights).
      q_roll_rate: 0.00968        # 1/(rad/s)^2
      q_roll: 0.09722             # 1/rad^2
      q_yaw_rate: 0.0009995       # 1/(rad/s)^2
      # lqr_schedule: r falling linearly with Omega (fig 4.8).  0.1 -> 0.03 measured: LPV
      # fig 4.14a sinusoid stable to 2.9 Hz (fig 4.14b), fig 4.13 stable; emulated plant
      # max |roll| 2.9 deg (default), 3.0 deg (speed_steps).  1 -> 0.1 (eq 4.104 at 0.5)
      # loses stability at 0.97 Hz and gives 8 / 15 deg on the plant; 0.1 -> 0.01 fails
      # fig 4.13 at 10 rad/s (too fast for 18.2 Hz).
      inner_r_at_design_min: 0.1  # 1/(N m)^2 at design_min_speed
      inner_r_at_design_max: 0.03 # 1/(N m)^2 at design_max_speed
      inner_fit_degree: 7         # lqr_schedule: fits of Omega*G(Omega), degree 7 as eq 2.6-2.8
                                  # (max fit error 0.4 % roll gains, 2 % yaw-rate gain; degree 5: 1.4 %, 10 %)
      # z-space poles = eigenvalues of this design at z_design_speed (eq 4.104-4.105):
      # lqr at 0.5 rad/s is the thesis's eq 4.104 (-3.01 +- 0.088j, -4.125; the ch 4
      # simulations); thesis_schedule (eq 2.6-2.8 loop, -4.46 +- 5.5j, -2.98) is stiff
      # enough for the emulated plant's stiction and yaw friction (see lateral.py)
      z_design_source: thesis_schedule
      z_design_penalty: 1.0       # 1/(N m)^2, LQR penalty when z_design_source = lqr
      z_design_speed: 2.5         # rad/s
      omega_rate_source: measured # measured | setpoint (see unicycle_control.lateral)
      # s, first-order filter on the Omegadot backward difference.  Lag costs stability:
      # LPV runs of fig 4.14a (feedback_lti) lose stability at 0.91 Hz with 0.05 s,
      # 0.64 Hz with 0.1 s, 0.52 Hz with 0.2 s (no filter: stable beyond 3 Hz; dropping
      # the term altogether, feedback_linearized: 0.90 Hz).
      omega_rate_filter_tau: 0.0
      omega_rate_limit: 50.0      # rad/s^2, clamp on |Omegadot|
      observer_process_noise: 1.0 # E(ww'), eq 4.139
      observer_roll_noise: 1.0e-4 # E(vv') roll, eq 4.139
      observer_yaw_noise: 1.0e-3  # E(vv') Omega*psidot, eq 4.139

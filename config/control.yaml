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
      speed_setpoint_min: 0.0     # rad/s
      speed_setpoint_max: 5.7     # rad/s (wheel-speed A/D saturation, ch 5)
/**/lateral_controller:
  ros__parameters:
    lateral:
      law: thesis_schedule        # eq 2.15 with inner gains eq 2.6-2.8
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

# Physical parameters of the unicycle robot (ROS 2 params format; every node reads them).
# Units and sources: unicycle_model/params.py.  The rigid-body set is docs/thesis.md's
# "one consistent parameter set": it reproduces eq 4.100 and the eq 2.3 pitch poles.
/**:
  ros__parameters:
    robot:
      gravity: 9.81                 # m/s^2
      wheel:
        radius: 0.2476617           # m    (k2 of eq 4.100)
        mass: 2.4                   # kg
        spin_inertia: 0.0893        # kg m^2 (I2w, eq 4.100)
        diametral_inertia: 0.04515  # kg m^2
      frame:
        mass: 24.6                  # kg
        com_height: 0.5355          # m above ground (0.28785 above the axle)
        inertia_x: 1.2056           # kg m^2 about own centre of mass
        inertia_y: 1.2351
        inertia_z: 0.13585
      turntable:
        mass: 23.0                  # kg (ch 5)
        com_height: 1.3070          # m above ground (1.05933 above the axle)
        inertia_xy: 0.52229         # kg m^2
        inertia_z: 1.035            # kg m^2 (disc R = 0.30 m)
      drive:
        pitch_gear_ratio: 72.0      # belt, ch 2
        yaw_gear_ratio: 25.0        # n_t, eq 4.100
        pitch_rotor_inertia: 3.28e-4    # kg m^2 motor side (72^2 x = 1.699 at the wheel joint)
        yaw_rotor_inertia: 1.42e-5      # kg m^2 motor side (25^2 x = 0.008875 at the turntable joint)
        wheel_joint_damping: 0.7903     # N m s/rad
        # fig 3.7 "small viscous term": yaw-motor no-load loss estimate, ~8e-6 N m s/rad at
        # the shaft (~3 mN m = ~1 % of rated torque at ~400 rad/s; J_rotor/B ~ 2 s spin-down)
        # x n_t^2 = 625.  Assumption (the thesis prints no number); 0.005 x 15 rad/s =
        # 0.075 N m stays well below the sliding level.  Sensitive: 0.02 pushes the
        # default scenario's turntable over 15 rad/s on some seeds (drag on the frame).
        turntable_joint_damping: 0.005  # N m s/rad at the turntable
        yaw_viscous_friction: 0.0245    # N m s/rad (f, eq 4.100)
      actuators:
        pitch_torque_limit: 3.0     # N m motor shaft (216 N m at the wheel)
        yaw_torque_limit: 0.6       # N m motor shaft (15 N m at the turntable)
        output_filter_hz: 50.0      # Hz, 2nd-order Butterworth (ch 2)
      # Yaw friction split (tiled lab floor, 55 psi).  What the thesis measured is the LUMPED
      # sliding friction opposing the commanded yaw torque, tire + drive train (the MRAC
      # estimate of eq 3.8/3.12, fig 3.17): xi_nom = 5.5/Omega (eq 3.124, ch 3 "Fast changes
      # in parameters"); the baseline C = 1.25 N m tuned at Omega = 4 (eq 2.14) covers both
      # ("the wheel and surface, as well as ... the turntable drive train", ch 2), and
      # 5.5/4 = 1.375.  Split: lumped = tire.coulomb_coefficient/Omega
      # + turntable_friction.coulomb (+ turntable_joint_damping * |turntable speed|)
      #   = 4.3/Omega + 0.35: within -15.5 % .. +14.5 % of 5.5/Omega over 1-5.7 rad/s
      #   (-0.8 % at 3.3, +3.6 % at 4, +6.8 % at 4.5 rad/s); a larger constant part would
      #   bend the 1/Omega law the thesis found "as predicted by Papadopoulos".
      tire:
        coulomb_coefficient: 4.3    # N m rad/s, tire share: least-squares fit of
                                    # k/Omega + 0.35 to 5.5/Omega (relative, 1-5.7 rad/s)
        coulomb_max: 5.3            # N m, pivot friction at standstill: (2/3) mu N a, N = 490 N
                                    # (50 kg), contact radius a = 20 mm (area N/p, p = 55 psi),
                                    # mu = 0.8 rubber on tile (assumption); reached < 0.81 rad/s
        stiction_ratio: 1.0         # no extra break-away: a rolling tire renews its footprint
                                    # (Papadopoulos: sideslip spring + scrubbing, Coulomb
                                    # plateau, eq 3.1-3.7; MRAC's model is c*sgn, eq 3.107);
                                    # ch 3 puts the stiction in the gear train
      turntable_friction:
        deadband: 2.5               # N m at the turntable, break-away at the high spot
                                    # (fig 3.6); angle dependence (gear high spot) and the
                                    # asymmetric stall torques: plant.turntable_* (plant.yaml)
        coulomb: 0.35               # N m at the turntable, sliding: fig 3.6 stall torque
                                    # 8.75 N m at a 10 N m command = 12.5 % mesh loss; at the
                                    # 2.5-3 N m it takes to move the turntable that is
                                    # 0.31-0.38 N m.  Fig 3.7: "essentially stiction plus a
                                    # small viscous friction" -- small next to the dead band
      sensors:
        sample_rate: 18.2           # Hz (ch 2)
        antialias_hz: 8.0           # Hz (ch 2)
        rate_gyro_noise: 0.002      # rad/s
        yaw_gyro_bias_initial: 0.002  # rad/s
        yaw_gyro_bias_walk: 0.0005  # rad/s/sqrt(s)
        vertical_gyro_noise: 0.001  # rad
        tachometer_noise: 0.01      # rad/s
        wheel_speed_limit: 5.7      # rad/s A/D saturation (ch 5)
        turntable_speed_limit: 60.0 # rad/s

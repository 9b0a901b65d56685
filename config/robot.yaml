# Physical parameters of the unicycle robot (ROS 2 params format; every node reads them).
# Units and sources: unicycle_model/params.py.  The rigid-body set is THESIS_NOTES'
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
        turntable_joint_damping: 0.02   # N m s/rad (fig 3.7: small)
        yaw_viscous_friction: 0.0245    # N m s/rad (f, eq 4.100)
      actuators:
        pitch_torque_limit: 3.0     # N m motor shaft (216 N m at the wheel)
        yaw_torque_limit: 0.6       # N m motor shaft (15 N m at the turntable)
        output_filter_hz: 50.0      # Hz, 2nd-order Butterworth (ch 2)
      tire:                         # tiled lab floor, 55 psi
        coulomb_coefficient: 5.5    # N m rad/s: c(Omega) = 5.5/Omega (eq 3.120)
        coulomb_max: 6.0            # N m cap at low speed
        stiction_ratio: 1.2
      turntable_friction:
        deadband: 2.5               # N m at the turntable (fig 3.6)
        coulomb: 2.0                # N m at the turntable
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

# Plant emulator parameters (ROS 2 params format), node `plant` in any namespace.
# Units, ranges and sources: unicycle_plant/params.py.  Physical robot: config/robot.yaml.
/**/plant:
  ros__parameters:
    plant:
      fidelity: linear              # linearized LPV rigid body (eq 4.84-4.85 + longitudinal)
      substep: 0.0025               # s, largest sub-step: 1/18.2 s split into 22 x 2.497 ms
      fall_angle: 0.35              # rad (~20 deg) |roll| or |pitch| => fallen (latched)
      turntable_overspeed_limit: 15.0   # rad/s relative to frame (assumption)
      noise: true                   # sensor white noise + yaw-gyro bias random walk
      surface: tile                 # tiled lab floor, 55 psi (robot.tire)
      initial_wheel_speed: 3.3      # rad/s (table 5.1 reference speed)
      initial_heading: 0.0          # rad
      initial_roll: 0.0             # rad
      initial_pitch: 0.0            # rad
      quantization_rate: 0.0        # rad/s A/D step of the rate gyros (0 = off)
      quantization_angle: 0.0       # rad A/D step of the vertical gyro (0 = off)
      quantization_speed: 0.0       # rad/s A/D step of the tachometers (0 = off)

# Plant emulator parameters (ROS 2 params format), node `plant` in any namespace.
# Units, ranges and sources: unicycle_plant/params.py.  Physical robot: config/robot.yaml.
/**/plant:
  ros__parameters:
    plant:
      fidelity: linear              # linear: linearized LPV rigid body (eq 4.84-4.85 +
                                    # longitudinal); nonlinear: three-body Kane model
      substep: 0.0025               # s, largest sub-step (linear): 22 x 2.497 ms per 1/18.2 s
      substep_nonlinear: 0.0055     # s, largest sub-step (nonlinear): 10 x 5.49 ms
      fall_angle: 0.35              # rad (~20 deg) |roll| or |pitch| => fallen (latched)
      turntable_overspeed_limit: 15.0   # rad/s relative to frame (assumption)
      noise: true                   # sensor white noise + yaw-gyro bias random walk
      # Environment (unicycle_model/environment.py).  Surfaces: tile (robot.tire, the
      # thesis's conditions), rubber_mat, dry_asphalt, wet_asphalt, pebbled_paving (assumed
      # friction scales 1.6 / 1.35 / 0.9 / 1.25, reasoning in
      # docs/thesis.md#chapter-3-friction-and-its-compensation).
      surface: tile                 # default surface (outside ground_map regions)
      tire_pressure: 55.0           # psi (eq 2.14); tire friction scales as (55/p)^0.5
      environment_file: ''          # YAML file with surface/ground_map/disturbances sections
                                    # (a scenario file): '' = uniform surface, no events
      rolling_resistance: false     # C_rr*N*r_w on the wheel (off: the thesis lumps rolling
                                    # losses in the viscous wheel term; on, the default
                                    # scenario passes 6/10 seeds instead of 7/10)
      # Tire yaw-friction model (unicycle_plant/friction.py): coulomb = Coulomb + stiction,
      # c(Omega) = robot.tire.coulomb_coefficient/|Omega|; papadopoulos = eq 3.1-3.7
      # sideslip + scrubbing with that Coulomb level as plateau.
      tire_model: coulomb
      sideslip_coefficient: 133.0   # N m/rad, K1 (papadopoulos; assumption: linear range
      scrub_coefficient: 21.5       # N m, K2     ends at 0.1 rad/s, damping split 50/50)
      footprint_length: 0.04        # m, l_fp (eq 3.3) at 55 psi
      papadopoulos_min_speed: 1.0   # rad/s, |Omega| floor in K2/Omega and t1
      # Turntable drive train (fig 3.6-3.7; levels in robot.turntable_friction).
      turntable_stall_model: symmetric  # asymmetric: fig 3.6 stall torques 8.75 / 13 N m
                                        # at a 10 N m command (friction.py)
      turntable_high_spot_depth: 0.0    # 0: angle independent; d: (1-d) x the high-spot
      turntable_high_spot_angle: 0.0    # rad        friction away from the high spot
      turntable_high_spot_width: 0.5    # rad (Gaussian sigma)
      initial_wheel_speed: 3.3      # rad/s (table 5.1 reference speed)
      initial_heading: 0.0          # rad
      initial_roll: 0.0             # rad
      initial_pitch: 0.0            # rad
      quantization_rate: 0.0        # rad/s A/D step of the rate gyros (0 = off)
      quantization_angle: 0.0       # rad A/D step of the vertical gyro (0 = off)
      quantization_speed: 0.0       # rad/s A/D step of the tachometers (0 = off)

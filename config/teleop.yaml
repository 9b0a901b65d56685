# Operator commander (unicycle_teleop): live setpoint sources over the scenario timeline.
# Units, ranges and sources: src/unicycle_teleop/unicycle_teleop/teleop_params.py.
/**/commander:
  ros__parameters:
    teleop:
      joy:                          # sensor_msgs/Joy, R/C mapping (like teleop_twist_joy)
        wheel_speed_axis: 1         # left stick vertical on most gamepads
        wheel_speed_center: 3.0     # rad/s with the stick centred
        wheel_speed_scale: 2.7      # rad/s at full stick: 0.3 .. 5.7, clamped to 0.5 .. 5.7
        heading_axis: 3             # right stick horizontal
        heading_mode: rate          # rate (R/C rudder) | absolute
        heading_scale: 0.35         # rad/s at full stick (= shaping.heading_rate_limit), + = left
        dead_zone: 0.05
        expo: 0.3
        enable_button: 4            # dead-man (LB on most gamepads); -1 = none
        trim_button: 6              # -1 = none
        hold_button: 5              # hold here (RB on most gamepads): press on, press off
      sources:                      # twist_mux semantics: higher priority wins while fresh
        joy_priority: 100
        joy_timeout: 0.5            # s
        cmd_vel_priority: 50
        cmd_vel_timeout: 0.5        # s
        setpoint_in_priority: 10
        setpoint_in_timeout: 1.0    # s (programs and teleop_keyboard republish at 10 Hz)
      shaping:
        # 1/s: half of chapter 4's circle-criterion sector -4.09 <= Omegadot/Omega <= 5.18
        # (eq 4.116-4.120 for the eq 4.105 design, as `design` computes it from our model;
        # the printed eq 4.120 -5.67 .. 3.85 is mirrored, see
        # docs/thesis.md#chapter-4-gain-scheduling-by-feedback-ltiing)
        speed_rate_up: 2.59
        speed_rate_down: 2.04
        min_live_speed: 0.5         # rad/s (ch 5: lowest stable speed); no live zero crossing
        heading_rate_limit: 0.35    # rad/s (20 deg/s)
        heading_limit: 100.0        # rad (16 turns): an absolute heading beyond is refused
      failsafe:
        cruise_speed: 3.0           # rad/s, heading held
        resume_timeline: false
      station_keeping:              # hold mode: a figure-eight (unicycle_teleop/station_keeping.py)
        wheel_speed: 2.5            # rad/s: lowest with turntable peak <= 0.85 x limit (results page)
        rate_fraction: 1.0          # peak heading rate 1.0 x shaping.heading_rate_limit
        max_correction: 0.15        # rad, each centre correction
        centre_periods: 4.0         # centre loop natural period, in figure periods
        ramp_periods: 0.35          # entry: swing ramp time, figure periods (rate <= steady peak)
        turntable_slope: -3.6       # rad/s per rad of heading turned at 2.5 rad/s (measured)
        centring_separation: 3.0    # turntable centring 3x slower than the centre loop
        hold_at_start: false        # true: hold from step 0 (the station_keeping scenario)
/**/teleop_keyboard:
  ros__parameters:
    keyboard:
      speed_step: 0.25              # rad/s per key press
      heading_step: 0.0872664626    # rad per key press (5 deg)
      publish_rate: 10.0            # Hz

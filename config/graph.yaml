# Node parameters of the graph (ROS 2 params format).  Physical parameters: robot.yaml;
# controllers: control.yaml; plant emulator: plant.yaml; compensator: friction.yaml.
# The graph runs in namespace /unicycle; keys match any namespace (/**/<node>).
/**:
  ros__parameters:
    use_sim_time: true              # lockstep: the plant publishes /clock
    graph:
      mode: lockstep                # lockstep | realtime (DESIGN §3)
      resend_after: 0.5             # s wall: re-publish a step that made no progress
      stall_timeout: 5.0            # s wall: report stalled participants and stop
      command_timeout_periods: 3    # realtime: older commands are lost -> zero torque
      executor: events              # events | single_threaded (make bench compares)
      null: false                   # true: null graph, messaging only (make bench)
    setpoint_limits:
      min_wheel_speed: 0.5          # rad/s, lowest stable speed (ch 5)
      max_wheel_speed: 5.7          # rad/s, wheel-speed A/D limit (ch 5)

/**/plant:
  ros__parameters:
    use_sim_time: false             # the plant owns time
    run:
      duration: 40.0                # s simulated (the runner sets it per scenario)
      seed: 1
      end_on_fall: true
      startup_timeout: 30.0         # s wall

/**/commander:
  ros__parameters:
    commander:
      scenario: default             # name in config/scenarios or a path

/**/recorder:
  ros__parameters:
    use_sim_time: true
    recorder:
      output_dir: runs/launch/bag   # the runner sets a fresh directory per run
      # every topic of the graph (DESIGN §4).  keep_all: the recorder may lag behind a fast
      # lockstep run without losing a message (keep_last 100 lost ~20 % on a loaded machine);
      # it drains its queue on SIGINT before closing the bag.
      topics:
        - /clock:rosgraph_msgs/msg/Clock:keep_all
        - imu:sensor_msgs/msg/Imu:keep_all
        - joint_states:sensor_msgs/msg/JointState:keep_all
        - truth:unicycle_msgs/msg/PlantTruth:keep_all
        - setpoint:unicycle_msgs/msg/Setpoint:keep_all,transient_local
        - wheel/torque_cmd:unicycle_msgs/msg/TorqueCommand:keep_all
        - lateral/torque_gs:unicycle_msgs/msg/TorqueCommand:keep_all
        - turntable/torque_cmd:unicycle_msgs/msg/TorqueCommand:keep_all
        - friction/state:unicycle_msgs/msg/FrictionState:keep_all
        - /diagnostics:diagnostic_msgs/msg/DiagnosticArray:keep_all

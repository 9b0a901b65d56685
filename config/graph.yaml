# Node parameters of the graph (ROS 2 params format).  Physical parameters: robot.yaml;
# controllers: control.yaml; plant emulator: plant.yaml; compensator: friction.yaml.
# The graph runs in namespace /unicycle; keys match any namespace (/**/<node>).
/**:
  ros__parameters:
    use_sim_time: true              # lockstep: the plant publishes /clock
    graph:
      mode: lockstep                # lockstep | realtime (docs/design.md)
      resend_after: 0.5             # s wall: re-publish a step that made no progress
      stall_timeout: 5.0            # s wall: report stalled participants and stop
      command_timeout_periods: 3    # realtime: older commands are stale
      command_grace_periods: 10     # realtime: stale -> command_loss this long, then uncontrolled
      command_loss: hold            # realtime: zero | hold | decay (measured: docs/design.md#time)
      pace: 0.0                     # lockstep: 1.0 = no faster than real time; 0 = flat out
      dead_after: 1.0               # s wall, realtime: a dead/silent participant ends the run (3)
      executor: events              # events | single_threaded (make bench compares)
      rt_priority: 0                # 1-99: SCHED_FIFO (needs CAP_SYS_NICE); 0 = off
                                    # (measured jitter: docs/performance.md#realtime-mode)
      cpu_affinity: ''              # CPU list, e.g. '1' or '0,2-3'; '' = every CPU
    setpoint_limits:
      min_wheel_speed: -5.7         # rad/s, backward: wheel-speed A/D limit (ch 5)
      max_wheel_speed: 5.7          # rad/s, wheel-speed A/D limit (ch 5); roll is
                                    # recoverable for |Omega| >= lateral.schedule_min_speed

/**/plant:
  ros__parameters:
    use_sim_time: false             # the plant owns time
    run:
      duration: 40.0                # s simulated (the runner sets it per scenario)
      seed: 1
      end_on_fall: true
      startup_timeout: 30.0         # s wall
      report_file: ''               # run report (unicycle_scenario.report): the runner sets
                                    # <run>/run_report.yaml; '' = none
      # participants (a string list): the runner sets them from unicycle_scenario.graph;
      # unset = wait for no node (only for the command publishers and sensor subscribers)

/**/commander:
  ros__parameters:
    commander:
      scenario: default             # name in config/scenarios or a path

/**/recorder:
  ros__parameters:
    use_sim_time: true
    recorder:
      output_dir: ''                # the runner and the launch set <run>/bag; '' = a fresh
                                    # runs/recorder-<timestamp>/bag (ros2 run)
      # topics: every topic of the graph (unicycle_scenario.graph.Graph.recorded_topics,
      # QoS by topic class: recorder_config.RECORDER_QOS); recorder.topics overrides it.
      chunk_size: 32768             # bytes of an MCAP chunk (a kill loses at most one)
      reorder_window: 1.0           # s of log time held and written in stamp order
      max_hold: 15.0                # s held at most while a topic published every step lags
      compression: zstd

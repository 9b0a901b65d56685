# State of the setpoint commander (commander -> anyone), one per setpoint it publishes.
std_msgs/Header header        # stamp of the setpoint this status goes with

string mode                   # "timeline", "live", "failsafe" or "hold" (station keeping)
string source                 # in charge: "timeline", "joy", "cmd_vel", "setpoint_in" (failsafe: the lost source; hold: the one that asked)
string event                  # what changed at this setpoint ("" when nothing did)
float64 wheel_speed           # the setpoint published [rad/s]
float64 heading               # the setpoint published [rad]
uint32 refused_joy            # refused inputs so far, per source (malformed, non-finite, out of range)
uint32 refused_cmd_vel
uint32 refused_setpoint_in

uint64 run_id                 # the run this message belongs to (graph.run_id; 0: none): the lockstep
                              # refuses another run's (a foreign publisher or a second graph)

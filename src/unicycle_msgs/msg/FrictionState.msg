# State of the yaw friction compensator (compensator -> anyone), one per step.
std_msgs/Header header

string method                 # active compensation law: "none", "baseline", "mrac_yaw", ...
float64 gamma_gs              # linear (gain-scheduled) command received [N*m, yaw motor shaft]
float64 gamma_out             # command sent to the turntable motor [N*m, yaw motor shaft]
float64 friction_estimate     # estimated tire-floor yaw friction [N*m, about the vertical axis]
float64 reference_yaw_rate    # reference-model yaw rate [rad/s] (NaN when the law has none)
float64 tracking_error        # yaw-rate tracking error, measured - reference [rad/s] (NaN if none)
float64[] parameters          # the law's adapted parameters (law-specific order, see parameter_names)
string[] parameter_names      # names (with units) of the entries of parameters
string[] fixes                # the fixes in effect, e.g. "error_reset(z=1)", "bound", "coulomb",
                              # "dither(a=0,beta=1)", "nominal(5.5/Omega)", "turntable_model"

uint64 run_id                 # the run this message belongs to (graph.run_id; 0: none): the lockstep
                              # refuses another run's (a foreign publisher or a second graph)

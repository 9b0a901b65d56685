# Operator / scenario setpoint for the controllers (commander -> controllers).
# header.stamp is the lockstep time t_k this setpoint is for.
std_msgs/Header header

float64 wheel_speed   # wheel speed setpoint Omega_ref [rad/s], positive = rolling forward (+x)
float64 heading       # heading setpoint psi_ref [rad], REP 103: counter-clockwise (left turn) positive
bool hold             # setpoint_in: true asks the commander to hold here (station keeping at its
                      # estimated position; wheel_speed and heading unused), false lets go;
                      # always false on the commander's setpoint

uint64 run_id                 # the run this message belongs to (graph.run_id; 0: none): the lockstep
                              # refuses another run's (a foreign publisher or a second graph)

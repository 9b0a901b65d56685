# A motor torque command, stamped with the lockstep time t_k of the sensor data it answers.
# Sign conventions are stated once in unicycle_model.conventions.
std_msgs/Header header

float64 torque        # commanded torque [N*m, at the motor shaft] (before gear ratio)
bool saturated        # true when the sender clamped the torque to its limit this step

uint64 run_id                 # the run this message belongs to (graph.run_id; 0: none): the lockstep
                              # refuses another run's (a foreign publisher or a second graph)

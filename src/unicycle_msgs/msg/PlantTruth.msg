# True state of the emulated robot (plant -> recorder, analysis). Controllers never read it.
# Angles: REP 103 (x forward, y left, z up). roll > 0: right side down (rotation about +x);
# pitch > 0: nose down / frame leaning forward (rotation about +y); heading CCW positive.
std_msgs/Header header

float64 roll                   # frame roll angle phi [rad]
float64 pitch                  # frame pitch angle theta [rad]
float64 heading                # heading (yaw) angle psi [rad]
float64 roll_rate              # [rad/s]
float64 pitch_rate             # [rad/s]
float64 yaw_rate               # [rad/s]
float64 wheel_angle            # wheel rotation relative to the frame [rad]
float64 wheel_speed            # wheel speed Omega relative to the frame [rad/s]
float64 turntable_angle        # turntable rotation relative to the frame [rad]
float64 turntable_speed        # turntable speed relative to the frame [rad/s]
float64 x                      # contact point, world x [m]
float64 y                      # contact point, world y [m]

float64 wheel_torque           # torque the pitch motor delivers [N*m, motor shaft] after limit and filter
float64 turntable_torque       # torque the yaw motor delivers [N*m, motor shaft] after limit and filter
float64 yaw_friction_torque    # tire-floor yaw friction torque acting on the robot [N*m, about vertical]
float64 turntable_friction_torque  # drive-train friction at the turntable [N*m, turntable axis]
float64 yaw_gyro_bias          # current yaw-rate gyro bias [rad/s]
bool yaw_stuck                 # tire-floor contact in stiction this step

string surface                 # active surface preset name
bool wheel_saturated           # pitch-motor command beyond its limit this step
bool turntable_saturated       # yaw-motor command beyond its limit this step
bool fallen                    # roll or pitch beyond the fall limit (run ends)
bool turntable_overspeed       # turntable speed beyond its limit
bool adc_wheel_saturated       # wheel-speed A/D channel at its limit this sample
bool adc_turntable_saturated   # turntable-speed A/D channel at its limit this sample

uint64 run_id                 # the run this message belongs to (graph.run_id; 0: none): the lockstep
                              # refuses another run's (a foreign publisher or a second graph)

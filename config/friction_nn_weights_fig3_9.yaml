# Neural-network friction estimator weights (unicycle_friction.neural, eq 3.23-3.27).
# Format: src/unicycle_friction/README.md "Weights file".
format: unicycle_friction.neural
version: 1
inputs: [yaw_rate, wheel_speed]
input_units: [rad/s, rad/s]
input_offset: [0.0, 3.9676328968682544]
input_scale: [0.856801415207209, 2.4547567530636005]
output_scale: 5.666482300362266
output_unit: N*m (yaw axis)
n_hidden: 6
w_hidden:
- [0.43016602994915293, -0.8216956030246435]
- [-2.2573784827738925, -2.307223248365124]
- [1.0228763391374758, 0.26289807418133043]
- [1.445984604668457, 0.8045858033809358]
- [0.0, 0.2195395511673803]
- [1.5655291530454771, -1.5087913466251104]
b_hidden: [-0.9506545991895785, -1.18373724296953, -0.03595866456890619, -0.4858313759488167, 0.03609358366792123,
  -1.637128597632262]
w_output: [0.3788884146468402, -1.6169591569966462, -0.8613374575657058, -1.4162847269222398, -0.04929093998108883,
  1.3159039741040846]
b_output: -0.15325352033324796
mask_hidden:
- [1, 1]
- [1, 1]
- [1, 1]
- [1, 1]
- [0, 1]
- [1, 1]
mask_output: [1, 1, 1, 1, 1, 1]
metadata: {made_by: 'friction_train runs/default-20261216-172734/bag runs/high_speed-20261216-172746/bag
    runs/speed_steps-20261216-172722/bag runs/surface_transition-20261216-172759/bag -o config/friction_nn_weights_fig3_9.yaml
    --plot /tmp/friction_nn_train/fig3_9.png --inputs yaw_rate,wheel_speed --hidden 6 --epochs 30 --prune 0.1
    --prune-epochs 10', date: '2026-12-16T17:39:22Z', bags: 'default-20261216-172734/bag (728 samples),
    high_speed-20261216-172746/bag (1092 samples), speed_steps-20261216-172722/bag (910 samples), surface_transition-20261216-172759/bag
    (546 samples)', teacher: eq 3.12 from the applied turntable command (yaw_model.friction_teacher),
  epochs: '40', train_rms_N_m: '1.3882', holdout_rms_N_m: '1.3314', teacher_rms_N_m: '1.6458', structure: '2
    of 2 inputs in use (yaw_rate, wheel_speed), 6 hidden, 17 weights kept of 18'}

# Neural-network friction estimator weights (unicycle_friction.neural, eq 3.23-3.27).
# Format: src/unicycle_friction/README.md "Weights file".
format: unicycle_friction.neural
version: 1
inputs: [yaw_rate, wheel_speed, torque_gs]
input_units: [rad/s, rad/s, N*m (yaw motor shaft)]
input_offset: [0.0, 3.9676328968682544, 0.0]
input_scale: [0.856801415207209, 2.4547567530636005, 0.06718307477219894]
output_scale: 5.666482300362266
output_unit: N*m (yaw axis)
n_hidden: 6
w_hidden:
- [-0.8871490514399518, -0.8182958259036276, -1.6569208008457539]
- [-0.5072059071623369, 0.30016586133024664, 0.4154783221978091]
- [0.0, 0.0, 0.0]
- [-0.30375434080269204, 0.521515215083012, -3.492228371548496]
- [0.6549579143728234, -0.35317361931250163, 0.7558110014284354]
- [-0.26878810193248787, 0.430551472531013, 0.0]
b_hidden: [-0.6522492393319311, -0.0015264222715191589, 0.006068190679345348, 0.2536930816618132, -0.03593641762046967,
  -0.008307683115284915]
w_output: [-0.48621294565579215, -0.1888903395521477, 0.0, -0.9163257612102901, -0.1982880098130786, 0.20709165323517817]
b_output: -0.02957092599265842
mask_hidden:
- [1, 1, 1]
- [1, 1, 1]
- [0, 0, 0]
- [1, 1, 1]
- [1, 1, 1]
- [1, 1, 0]
mask_output: [1, 1, 0, 1, 1, 1]
metadata: {made_by: friction_train runs/default-20261216-172734/bag runs/high_speed-20261216-172746/bag
    runs/speed_steps-20261216-172722/bag runs/surface_transition-20261216-172759/bag -o config/friction_nn_weights.yaml
    --plot /tmp/friction_nn_train/default.png --hidden 6 --epochs 30 --prune 0.1 --prune-epochs 10, date: '2026-12-16T17:39:13Z',
  bags: 'default-20261216-172734/bag (728 samples), high_speed-20261216-172746/bag (1092 samples), speed_steps-20261216-172722/bag
    (910 samples), surface_transition-20261216-172759/bag (546 samples)', teacher: eq 3.12 from the applied
    turntable command (yaw_model.friction_teacher), epochs: '40', train_rms_N_m: '0.7722', holdout_rms_N_m: '0.7612',
  teacher_rms_N_m: '1.6458', structure: '3 of 3 inputs in use (yaw_rate, wheel_speed, torque_gs), 6 hidden,
    19 weights kept of 24'}

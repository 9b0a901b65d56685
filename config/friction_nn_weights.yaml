# Neural-network friction estimator weights (unicycle_friction.neural, eq 3.23-3.27).
# Format: src/unicycle_friction/README.md "Weights file".
format: unicycle_friction.neural
version: 1
inputs:
- yaw_rate
- wheel_speed
input_units:
- rad/s
- rad/s
input_offset:
- 0.0
- 3.9676328968682544
input_scale:
- 0.856801415207209
- 2.4547567530636005
output_scale: 5.666482300362266
output_unit: N*m (yaw axis)
n_hidden: 6
w_hidden:
- - 0.24290976461760655
  - -0.7065213813513942
- - -1.5237372758920786
  - -1.3645635967893017
- - 0.4470564076080718
  - 0.3072429194149899
- - 0.38795144127837256
  - 0.5446455378676204
- - 0.0879233888708576
  - 0.257236400743954
- - 0.4203936726904629
  - -0.8020684199815337
b_hidden:
- -0.4625506404329363
- -1.4915553445180207
- 0.11226077875953568
- 0.0017392995837190461
- 0.04975120419645
- -0.5356017627687116
w_output:
- 0.5552239400796117
- -1.1755114101515147
- -0.3015697383779034
- -0.6342956622730535
- -0.05406399176429939
- 0.501610821951261
b_output: -0.3815440535242857
mask_hidden:
- - 1
  - 1
- - 1
  - 1
- - 1
  - 1
- - 1
  - 1
- - 1
  - 1
- - 1
  - 1
mask_output:
- 1
- 1
- 1
- 1
- 1
- 1
metadata:
  made_by: friction_train /tmp/h9nn_runs/default-20261216-172734/bag /tmp/h9nn_runs/high_speed-20261216-172746/bag
    /tmp/h9nn_runs/speed_steps-20261216-172722/bag /tmp/h9nn_runs/surface_transition-20261216-172759/bag
    -o /tmp/h9nn_2.yaml --epochs 20 --inputs yaw_rate,wheel_speed
  date: '2026-12-16T17:29:01Z'
  bags: bag (728 samples), bag (1092 samples), bag (910 samples), bag (546 samples)
  teacher: eq 3.12 from the applied turntable command (yaw_model.friction_teacher)
  epochs: '20'
  train_rms_N_m: '1.4660'
  holdout_rms_N_m: '1.4680'
  teacher_rms_N_m: '1.6458'
  structure: 2 of 2 inputs in use (yaw_rate, wheel_speed), 6 hidden, 18 weights kept of 18

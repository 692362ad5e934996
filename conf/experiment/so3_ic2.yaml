# @package _global_
# Paper, section "AGAT for an SMS on a Lie group", Remark 1, initial condition (ii) (figure fig10).
# R(0): the printed 45° rotation about z with entries rounded to 0.7071, so RᵀR ≠ I (off by ~1.7e-5). Under
# initial_state_policy=project it becomes the nearest rotation (recorded in meta.json); strict refuses it.
# T = 60 s on a 1 ms output grid: the paper-figure reproductions (entries, ‖u‖) show the first 20 s; the runs go on
# so that each settles below 1e-3 rad (t_settle; the gains are overdamped). The inertia reading is a config group
# (inertia=default | inertia=alt_0p2).
defaults:
  - /inertia: default
experiment:
  name: so3_ic2
  manifold: so3
  reference:              # the free ("dummy") rigid body
    inertia: [[1.0, 0.0, 0.0], [0.0, 1.2, 0.0], [0.0, 0.0, 2.0]]
    R0: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    momentum0: [-0.8, -0.3, -0.5]     # 𝕀_d Ω_d(0)
  system:
    R0: [[0.7071, 0.7071, 0.0], [-0.7071, 0.7071, 0.0], [0.0, 0.0, 1.0]]
    momentum0: [1.0, 2.2, 5.1]        # 𝕀 Ω(0)
controller:
  kp: 1.0                 # not given in the paper for SO(3); P carries the gain
  f_diss: [-3.5, -3.5, -3.7]
  p: [4.0, 4.5, 4.2]
horizon: 60.0
output_dt: 0.001

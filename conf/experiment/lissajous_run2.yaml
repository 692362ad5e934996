# @package _global_
# Paper, section "AGAT on Lissajous curve", second simulation (figures liss21-liss23).
# Reference γ_r(t) = (cos t, sin 2t, sin 3t) = ψ1(t) (analytic, exact derivatives), printed state at t = 0
# (1, 0, 0 | 0, 2, 3) checked against it.
# The printed system state is ψ1(1), ψ1'(1) rounded to 4 digits (|h(q0)| ≈ 1e-3): under the default
# initial_state_policy=project it moves by ≈ 3e-4 onto L (recorded in meta.json); strict refuses it.
# The paper states no horizon; we use T = 20 s on a 1 ms output grid.
experiment:
  name: lissajous_run2
  manifold: lissajous
  reference:
    kind: psi1_of_t
    q0: [1.0, 0.0, 0.0]
    v0: [0.0, 2.0, 3.0]
  system:
    q0: [0.54, 0.9093, 0.1411]
    v0: [-0.8415, -0.8323, -2.97]
controller:
  kp: 5.3
  f_diss: -1.6
horizon: 20.0
output_dt: 0.001

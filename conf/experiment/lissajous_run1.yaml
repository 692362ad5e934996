# @package _global_
# Paper, section "AGAT on Lissajous curve", first simulation (figures liss11-liss13).
# Reference γ_r(t) = (cos(sin t), sin(2 sin t), sin(3 sin t)) (analytic, exact derivatives), printed state at t = 0
# (1, 0, 0 | 0, 2, 3) checked against it.
# The printed system state is not on L (|h(q0)| ≈ 3) and its velocity is not tangent: under the default
# initial_state_policy=project it is mapped to the nearest point of L and the tangential part of the velocity there
# (recorded in meta.json); initial_state_policy=strict refuses it. See ERRATA.md (Lissajous) for one-sign corrections.
# The paper states no horizon; we use T = 20 s on a 1 ms output grid.
experiment:
  name: lissajous_run1
  manifold: lissajous
  reference:
    kind: psi1_of_sin_t
    q0: [1.0, 0.0, 0.0]
    v0: [0.0, 2.0, 3.0]
  system:
    q0: [-0.82, 0.9386, 0.9672]
    v0: [-1.197, 1.1346, 2.0798]
controller:
  kp: 5.4
  f_diss: -1.2
horizon: 20.0
output_dt: 0.001

# @package _global_
# lissajous_run1 as probably intended: the printed system position (−0.82, 0.9386, 0.9672) is 3 off L (|h| ≈ 3);
# flipping the sign of its y coordinate lands within 8.1e-5 of L (ERRATA.md, Lissajous S2). Each one-sign flip does
# (by the symmetries of h); the y-flip is the likeliest because only there is the printed velocity nearly tangent to L
# (|cos| 0.978 against 0.04 and 0.54; it is 2ψ1'(2.5), tangent at ψ1(2.5) = (−0.80, −0.96, 0.94), near this point). The printed velocity is kept; under the default initial_state_policy=project the position moves
# < 1e-4 onto L and the velocity is replaced by its tangential part there, as for lissajous_run1 (recorded in
# meta.json). Reference, gains and horizon are lissajous_run1's. Self-contained (no include of lissajous_run1): DVC
# tracks each experiment file as the params of exactly its runs; tests/stages/test_dvc_params.py checks it equals
# lissajous_run1 apart from q0 and the name.
experiment:
  name: lissajous_run1_flip
  manifold: lissajous
  reference:
    kind: psi1_of_sin_t
    q0: [1.0, 0.0, 0.0]
    v0: [0.0, 2.0, 3.0]
  system:
    q0: [-0.82, -0.9386, 0.9672]
    v0: [-1.197, 1.1346, 2.0798]
controller:
  kp: 5.4
  f_diss: -1.2
horizon: 20.0
output_dt: 0.001

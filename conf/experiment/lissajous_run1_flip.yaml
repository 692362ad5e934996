# @package _global_
# lissajous_run1 as probably intended: the printed system position (−0.82, 0.9386, 0.9672) is 3 off L (|h| ≈ 3);
# flipping the sign of its y coordinate lands within 8.1e-5 of L (ERRATA.md, Lissajous S2). Each one-sign flip does
# (by the symmetries of h); the y-flip is the likeliest because only there is the printed velocity nearly tangent to L
# (|cos| 0.978 against 0.04 and 0.54; it is 2ψ1'(2.5), tangent at ψ1(2.5) = (−0.80, −0.96, 0.94), near this point). The printed velocity is kept; under the default initial_state_policy=project the position moves
# < 1e-4 onto L and the velocity is replaced by its tangential part there, as for lissajous_run1 (recorded in
# meta.json). Reference, gains and horizon are lissajous_run1's.
defaults:
  - lissajous_run1
experiment:
  name: lissajous_run1_flip
  system:
    q0: [-0.82, -0.9386, 0.9672]

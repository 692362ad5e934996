# @package _global_
# Paper, section "AGAT on S²", first set of initial conditions (figures fig1-fig3).
# The paper states no horizon; we use T = 20 s on a 1 ms output grid.
experiment:
  name: s2_run1
  manifold: s2
  reference:            # the "dummy spherical pendulum", driven by a constant force u
    q0: [0.7071067811865476, 0.0, 0.7071067811865476]   # (1/√2, 0, 1/√2)
    v0: [3.0, 0.0, -3.0]
    u: [1.0, 2.0, -1.0]
  system:
    q0: [-1.0, 0.0, 0.0]
    v0: [0.0, 1.0, 0.0]
controller:
  kp: 3.7
  f_diss: -4.0
horizon: 20.0
output_dt: 0.001

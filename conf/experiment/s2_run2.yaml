# @package _global_
# Paper, section "AGAT on S²", second set of initial conditions (figures fig4-fig6).
# The printed system velocity (1, 2, 2) is not tangent to S² at (0, -1, 0): ⟨q0, v0⟩ = -2. Under the default
# initial_state_policy=project it becomes (1, 0, 2) (recorded in meta.json); initial_state_policy=strict refuses it.
# The paper states no horizon; we use T = 20 s on a 1 ms output grid.
experiment:
  name: s2_run2
  manifold: s2
  reference:
    q0: [0.5773502691896258, 0.5773502691896258, 0.5773502691896258]   # (1/√3, 1/√3, 1/√3)
    v0: [3.0, 0.0, -3.0]
    u: [1.0, 2.0, 1.0]
  system:
    q0: [0.0, -1.0, 0.0]
    v0: [1.0, 2.0, 2.0]
controller:
  kp: 4.0
  f_diss: -5.7
horizon: 20.0
output_dt: 0.001

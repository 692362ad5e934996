# @package _global_
# so3_ic1 with the other reading of the printed inertia, inertia=alt_0p2 ([[4,1,1],[1,5,0.2],[1,0.2,6.3]]: the
# only reading that satisfies the rigid-body triangle inequality; see ERRATA.md, SO(3) #9).
# Self-contained (no include of so3_ic1): DVC tracks each experiment file as the params of exactly its runs
# (dvc.yaml); tests/stages/test_dvc_params.py checks it equals so3_ic1 apart from the inertia and the name.
defaults:
  - /inertia: alt_0p2
experiment:
  name: so3_ic1_alt0p2
  manifold: so3
  reference:              # the free ("dummy") rigid body
    inertia: [[1.0, 0.0, 0.0], [0.0, 1.2, 0.0], [0.0, 0.0, 2.0]]
    R0: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    momentum0: [-0.8, -0.3, -0.5]     # 𝕀_d Ω_d(0)
  system:
    R0: [[0.36, 0.48, -0.8], [-0.8, 0.6, 0.0], [0.48, 0.64, 0.6]]
    momentum0: [1.0, 2.2, 5.1]        # 𝕀 Ω(0)
controller:
  kp: 1.0                 # not given in the paper for SO(3); P carries the gain
  f_diss: [-3.5, -3.5, -3.7]
  p: [4.0, 4.5, 4.2]
horizon: 60.0
output_dt: 0.001

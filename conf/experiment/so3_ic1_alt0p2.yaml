# @package _global_
# so3_ic1 with the other reading of the printed inertia, inertia=alt_0p2 ([[4,1,1],[1,5,0.2],[1,0.2,6.3]]: the
# only reading that satisfies the rigid-body triangle inequality; see ERRATA.md, SO(3) #9).
defaults:
  - so3_ic1
  - override /inertia: alt_0p2
experiment:
  name: so3_ic1_alt0p2

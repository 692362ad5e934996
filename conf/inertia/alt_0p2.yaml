# Alternative reading of the printed inertia (see conf/inertia/default.yaml and ERRATA.md (SO(3))): keep 0.2 as the
# (2,3) entry and make the matrix symmetric, [[4,1,1],[1,5,0.2],[1,0.2,6.3]]. Checked SPD at load time.
name: alt_0p2
matrix:
  - [4.0, 1.0, 1.0]
  - [1.0, 5.0, 0.2]
  - [1.0, 0.2, 6.3]

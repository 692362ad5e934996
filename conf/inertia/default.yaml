# The rigid body's inertia 𝕀 (section "AGAT for an SMS on a Lie group", Remark 1). The printed matrix
#   4 & 1 & 1 \\ 1 5 & 0.2 & 2 \\ 1 & 2 & 6.3
# is not a 3×3 symmetric matrix (row 2 has four numbers). Default reading: drop the stray 0.2, which makes row 2
# (1, 5, 2) and the matrix symmetric with row 3 (1, 2, 6.3). See ERRATA.md (SO(3)). Checked SPD at load time.
name: default
matrix:
  - [4.0, 1.0, 1.0]
  - [1.0, 5.0, 2.0]
  - [1.0, 2.0, 6.3]

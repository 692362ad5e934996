# Theorem 2 (thm2eqn) on SO(3), derived in pipeline/control/agat_lie.py. Gains kp, f_diss, p come from the
# experiment (the paper gives P and F_diss for its SO(3) example but no K_p: we use K_p = 1).
name: agat_lie
law: agat_lie
variant: exact
u_max: 1.0e6

# Theorem 1 (thm11), derived so that the error obeys the designed error dynamics errdyn exactly
# (see pipeline/control/agat.py). Gains kp, f_diss come from the experiment.
name: agat_exact
law: agat
variant: exact
u_max: 1.0e6

# Default solver: explicit Runge-Kutta of order 8 (scipy solve_ivp DOP853) at tight tolerances.
name: dop853
method: DOP853
rtol: 1.0e-10
atol: 1.0e-12
reproject_every: 0.5
max_step: 0.05

# What the paper's authors used: MATLAB ode45 (Dormand-Prince 5(4), = scipy RK45) with ode45's default tolerances.
name: ode45
method: RK45
rtol: 1.0e-3
atol: 1.0e-6
reproject_every: 0.5
max_step: 0.05

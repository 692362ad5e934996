# Basin study on S² : n system initial states (γ uniform on S², γ̇ isotropic Gaussian in T_γS²) against the
# reference, u_ref and gains of `experiment`, for every controller in `laws`; plus a (K_p, F_diss) grid.
#   python -m pipeline.stages.sweep sweep=s2_basin sweep.n=10000
name: s2_basin
experiment: s2_run1
laws: [agat_exact, agat_printed, bullo_murray]
n: 200                 # modest default so that `make reproduce` stays fast; use sweep.n=10000 for the study
seed: 20240601
velocity_std: 1.0      # rad/s per tangent coordinate
horizon: 20.0
tol: 1.0e-3            # converged: error < tol from the first time below it until the horizon
method: dop853         # compiled, per-trajectory adaptive (DOP853 | dopri5 = ode45)
rtol: 1.0e-8
atol: 1.0e-10
u_max: 1.0e4            # the cap of every law here: any real actuator saturates far below (a test shows the outcome
                       # class of sampled states is the same at 1e4 and 1e6); null = each controller's own u_max
max_steps: 20000       # per trajectory; rows stopped by it are counted not_converged and reported as step_limited
chunk: 512             # states per compiled call (progress is reported between calls)
shard: 0               # this job integrates block `shard` of `shards` of the sampled states (sweep_merge joins them)
shards: 1
grid:
  laws: [bullo_murray]
  kp: [0.5, 1.0, 3.7, 10.0]
  f_diss: [-0.5, -1.0, -4.0, -10.0]
  n: 50

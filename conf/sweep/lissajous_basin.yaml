# Basin study on the Lissajous curve L: n system initial states (γ uniform in arc length on L, γ̇ = s t_γ with
# s ~ N(0, velocity_std²)) against the reference and gains of `experiment` (run 2: γ_r = ψ1(t)), for every law.
#   python -m pipeline.stages.sweep sweep=lissajous_basin sweep.n=10000
name: lissajous_basin
experiment: lissajous_run2
laws: [agat_exact, agat_printed]
n: 300
seed: 20240603
velocity_std: 1.0      # tangent speed
horizon: 20.0
tol: 1.0e-3            # converged: the arc-length error settles below tol by the horizon
method: dop853
rtol: 1.0e-8
atol: 1.0e-10
u_max: 1.0e4           # the cap of every law here (as on S²); null = each controller's own u_max
max_steps: null
chunk: 512
shard: 0
shards: 1
grid: null

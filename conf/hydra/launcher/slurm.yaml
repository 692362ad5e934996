# SLURM cluster launcher for multiruns (hydra-submitit-launcher):
#   python -m pipeline.simulate -m hydra/launcher=slurm experiment=s2_run1 controller.kp=1,2,4
# Adjust partition / time to the cluster; every job is one single run (a few seconds to minutes on one core).
defaults:
  - submitit_slurm

timeout_min: 60
cpus_per_task: 1
tasks_per_node: 1
mem_gb: 2
nodes: 1
partition: null
array_parallelism: 64
submitit_folder: ${hydra.sweep.dir}/.submitit/%j

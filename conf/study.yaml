# The composed config of the sweep stage (python -m pipeline.sweep sweep=<name>): pick a study from conf/sweep/.
defaults:
  - _self_
  - sweep: s2_basin
  - override hydra/job_logging: stdout

results_dir: results
progress: true

hydra:
  run:
    dir: ${results_dir}/sweeps/${sweep.name}
  sweep:
    dir: ${results_dir}/multirun/${sweep.name}
    subdir: ${hydra:job.override_dirname}
  output_subdir: null
  job:
    chdir: false

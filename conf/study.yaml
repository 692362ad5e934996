# The composed config of the sweep stage (python -m pipeline.sweep sweep=<name>): pick a study from conf/sweep/.
defaults:
  - _self_
  - sweep: s2_basin

results_dir: results
progress: true

hydra:
  run:
    dir: ${results_dir}/sweeps/${sweep.name}
  output_subdir: null
  job:
    chdir: false

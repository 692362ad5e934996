# agat: the composed run config. Pick parts with experiment=…, controller=…, solver=…; override any key on the
# command line (controller.kp=2). The schema (types of every key) is pipeline/stages/config.py:RunConfig.
defaults:
  - base_config
  - _self_
  - solver: dop853
  - controller: agat_exact
  - experiment: s2_run1

hydra:
  run:
    dir: ${results_dir}/runs/${run_id}
  sweep:
    dir: ${results_dir}/multirun/${run_id}
    subdir: ${hydra:job.override_dirname}
  job:
    chdir: false
    config:
      override_dirname:
        exclude_keys: [experiment, controller, solver, results_dir, progress]
  output_subdir: .hydra

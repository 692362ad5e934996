# agat: the composed run config. Pick parts with experiment=…, controller=…, solver=…; override any key on the
# command line (controller.kp=2). The schema (types of every key) is pipeline/stages/config.py:RunConfig.
defaults:
  - base_config
  - _self_
  - solver: dop853
  - controller: agat_exact
  - experiment: s2_run1
  - override hydra/job_logging: stdout   # no <job>.log file: a run folder is written aside and swapped in whole

hydra:
  run:
    dir: ${results_dir}/runs/${run_id}
  sweep:                # one folder for every multirun: swept choices (controller=a,b) must not pick it (issue 13)
    dir: ${results_dir}/multirun
    subdir: ${run_id}/${hydra:job.override_dirname}
  job:
    chdir: false
    config:
      override_dirname:
        exclude_keys: [experiment, controller, results_dir, progress, run_id]
  output_subdir: null   # .hydra/ is written by the task into the staged folder (pipeline/stages/cli.py:stage_task)
  help:                 # this app's own groups only (Hydra's default lists every folder of conf/, sweep/ included)
    app_name: simulate
    template: |-
      python -m pipeline.stages.simulate [group=option ...] [key=value ...]   (one run; -m for a multirun)

      == Configuration groups (options: the files in conf/<group>/) ==
      experiment   the paper's experiment (conf/experiment/)
      controller   the tracking law (conf/controller/)
      solver       the integrator (conf/solver/)
      inertia      the reading of the printed inertia, SO(3) only (conf/inertia/)

      == Config (override any key: controller.kp=2; types in pipeline/stages/config.py) ==
      $CONFIG
      $FLAGS_HELP

# The composed config of the sweep stage (python -m pipeline.sweep sweep=<name>): pick a study from conf/sweep/.
defaults:
  - base_study          # the schema: pipeline/stages/config.py:StudyConfig
  - _self_
  - sweep: s2_basin
  - override hydra/job_logging: stdout

results_dir: results
progress: true

hydra:
  run:
    dir: ${results_dir}/sweeps/${sweep.name}
  sweep:                # as conf/config.yaml: the swept study (sweep=a,b) must not pick the sweep folder
    dir: ${results_dir}/multirun
    subdir: ${sweep.name}/${hydra:job.override_dirname}
  output_subdir: null
  help:                 # this app's own group only
    app_name: sweep
    template: |-
      python -m pipeline.stages.sweep sweep=<study> [sweep.key=value ...]   (a basin study; -m for shards)

      == Configuration groups (options: the files in conf/<group>/) ==
      sweep        the basin study (conf/sweep/); its experiment and laws are keys of it

      == Config (override any key: sweep.n=10000; types in pipeline/stages/config.py) ==
      $CONFIG
      $FLAGS_HELP
  job:
    chdir: false

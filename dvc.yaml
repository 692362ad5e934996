# The paper's experiments as DVC stages. `dvc repro` (or `make reproduce`) reruns only what changed.
# The list of runs lives in conf/pipeline.yaml; each run is `python -m pipeline.stages.simulate experiment=… controller=…`.
vars:
  - conf/pipeline.yaml

stages:
  simulate:
    foreach: ${runs}
    do:
      cmd: python -m pipeline.stages.simulate experiment=${item.experiment} controller=${item.controller} progress=false
      deps:
        - pipeline/stages/simulate.py
        - pipeline/stages/config.py
        - pipeline/spec.py
        - pipeline/sim
        - pipeline/families
        - pipeline/geometry
        - pipeline/control
        - conf/config.yaml
        - conf/experiment   # whole folder: experiments may include one another (defaults)
        - conf/controller/${item.controller}.yaml
        - conf/solver
        - conf/inertia
      outs:
        - results/runs/${key}

  metrics:
    cmd: python -m pipeline.stages.metrics
    deps:
      - pipeline/stages/metrics.py
      - pipeline/analysis/run_metrics.py
      - pipeline/plots/tables.py
      - conf/pipeline.yaml
      - results/runs
    metrics:
      - results/metrics.json:
          cache: false
    outs:
      - results/tables:
          cache: false
      - results/plots:
          cache: false

  figures:
    cmd: python -m pipeline.stages.figures
    deps:
      - pipeline/stages/figures.py
      - pipeline/plots
      - conf/pipeline.yaml
      - results/runs
    outs:
      - figures:
          cache: false

  # Issue 6: the basin studies at a modest N (listed in conf/pipeline.yaml, configs in conf/sweep/).
  sweep:
    foreach: ${sweeps}
    do:
      cmd: python -m pipeline.stages.sweep sweep=${key} ${item.args} progress=false
      deps:
        - pipeline/stages/sweep.py
        - pipeline/stages/config.py
        - pipeline/spec.py
        - pipeline/sim
        - pipeline/analysis/basin.py
        - pipeline/families
        - pipeline/geometry
        - pipeline/control
        - conf/study.yaml
        - conf/sweep/${key}.yaml
        - conf/experiment
        - conf/controller
        - conf/inertia
      outs:
        - results/sweeps/${key}/outcomes.parquet
      metrics:
        - results/sweeps/${key}/summary.json:
            cache: false

  sweep_figures:
    foreach: ${sweeps}
    do:
      cmd: python -m pipeline.stages.sweep_figures --sweep results/sweeps/${key} --out results/sweeps/${key}/figures
      deps:
        - pipeline/stages/sweep_figures.py
        - pipeline/plots
        - results/sweeps/${key}/outcomes.parquet
        - results/sweeps/${key}/summary.json
      outs:
        - results/sweeps/${key}/figures:
            cache: false

  report:
    cmd: python -m pipeline.stages.report
    deps:
      - pipeline/stages/report.py
      - results/metrics.json
      - results/tables
      - figures
      - ERRATA.md
      - results/sweeps/s2_basin/summary.json
      - results/sweeps/so3_basin/summary.json
    outs:
      - results/REPORT.md:
          cache: false

plots:
  - results/plots:
      x: t
      y: [error, u_norm]
      x_label: t [s]
      y_label: tracking error [rad] / |u|

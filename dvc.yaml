# The paper's experiments as DVC stages. `dvc repro` (or `make reproduce`) reruns only what changed.
# The list of runs lives in conf/pipeline.yaml; each run is `python -m pipeline.stages.simulate experiment=… controller=…`.
# Issue 12: every output is `persist: true` — DVC does not delete it before running the stage. Each stage checks its
# inputs first and replaces its outputs only when it succeeded (runs are written aside and swapped in), so a failed
# `dvc repro` (e.g. `dvc repro -s metrics` with runs missing) costs no committed output. Recovery, should an output
# be lost anyway: `dvc checkout <out>` for the cached ones (runs, outcomes.parquet), `git checkout -- <out>` for the
# committed ones (metrics, tables, plots, figures, REPORT.md, summary.json).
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
        - results/runs/${key}:
            persist: true

  metrics:
    cmd: python -m pipeline.stages.metrics --prune
    deps:
      - pipeline/stages/metrics.py
      - pipeline/analysis/run_metrics.py
      - pipeline/plots/tables.py
      - pipeline/plots/labels.py
      - conf/pipeline.yaml
      - results/runs
    metrics:
      - results/metrics.json:
          cache: false
          persist: true
    outs:
      - results/tables:
          cache: false
          persist: true
      - results/plots:
          cache: false
          persist: true

  figures:
    cmd: python -m pipeline.stages.figures --prune
    deps:
      - pipeline/stages/figures.py
      - pipeline/plots
      - conf/pipeline.yaml
      - results/runs
    outs:
      - figures:
          cache: false
          persist: true

  # The basin studies (listed in conf/pipeline.yaml, configs in conf/sweep/).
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
        - results/sweeps/${key}/outcomes.parquet:
            persist: true
      metrics:
        - results/sweeps/${key}/summary.json:
            cache: false
            persist: true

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
            persist: true

  report:
    cmd: python -m pipeline.stages.report
    deps:
      - pipeline/stages/report.py
      - pipeline/plots/labels.py
      - results/metrics.json
      - results/tables
      - figures
      - ERRATA.md
      - results/runs
      - results/sweeps/s2_basin/summary.json
      - results/sweeps/so3_basin/summary.json
      - results/sweeps/lissajous_basin/summary.json
    outs:
      - results/REPORT.md:
          cache: false
          persist: true

plots:
  - results/plots:
      x: t
      y: [error, u_norm]
      x_label: t [s]
      y_label: tracking error [rad] / |u|

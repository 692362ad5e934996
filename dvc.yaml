# The paper's experiments as DVC stages. `dvc repro` (or `make reproduce`) reruns only what changed.
# The list of runs lives in conf/pipeline.yaml; each run is `python -m pipeline.simulate experiment=… controller=…`.
vars:
  - conf/pipeline.yaml

stages:
  simulate:
    foreach: ${runs}
    do:
      cmd: python -m pipeline.simulate experiment=${item.experiment} controller=${item.controller} progress=false
      deps:
        - pipeline/simulate.py
        - pipeline/integrate.py
        - pipeline/config.py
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
    cmd: python -m pipeline.metrics
    deps:
      - pipeline/metrics.py
      - pipeline/analysis.py
      - pipeline/tables.py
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
    cmd: python -m pipeline.figures
    deps:
      - pipeline/figures.py
      - pipeline/plotting.py
      - pipeline/families
      - conf/pipeline.yaml
      - results/runs
    outs:
      - figures:
          cache: false

  # Issue 6: the S² basin study at a modest N (conf/sweep/s2_basin.yaml; the full study is sweep.n=10000).
  sweep_s2_basin:
    cmd: python -m pipeline.sweep sweep=s2_basin sweep.n=40 sweep.max_steps=20000 sweep.grid.n=8 "sweep.grid.kp=[1.0,10.0]" "sweep.grid.f_diss=[-1.0,-10.0]" progress=false
    deps:
      - pipeline/sweep.py
      - pipeline/batch.py
      - pipeline/basin.py
      - pipeline/sampling.py
      - pipeline/config.py
      - pipeline/families
      - pipeline/geometry
      - pipeline/control
      - conf/study.yaml
      - conf/sweep/s2_basin.yaml
      - conf/experiment/s2_run1.yaml
      - conf/controller
    outs:
      - results/sweeps/s2_basin/outcomes.parquet
    metrics:
      - results/sweeps/s2_basin/summary.json:
          cache: false

  sweep_figures_s2_basin:
    cmd: python -m pipeline.sweep_figures --sweep results/sweeps/s2_basin --out results/sweeps/s2_basin/figures
    deps:
      - pipeline/sweep_figures.py
      - pipeline/plotting.py
      - results/sweeps/s2_basin/outcomes.parquet
      - results/sweeps/s2_basin/summary.json
    outs:
      - results/sweeps/s2_basin/figures:
          cache: false

  report:
    cmd: python -m pipeline.report
    deps:
      - pipeline/report.py
      - results/metrics.json
      - results/tables
      - figures
      - ERRATA.md
      - results/sweeps/s2_basin/summary.json
    outs:
      - results/REPORT.md:
          cache: false

plots:
  - results/plots:
      x: t
      y: [error, u_norm]
      x_label: t [s]
      y_label: tracking error [rad] / |u|

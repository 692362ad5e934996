# The paper's experiments as DVC stages. `dvc repro` (or `make reproduce`) reruns only what changed.
# The list of runs lives in conf/pipeline.yaml; each run is `python -m pipeline.stages.simulate experiment=… controller=…`,
# the runs of one family (s2, lissajous, so3) simulated in one process by its stage simulate-<family> (written from
# that list). `make reproduce` runs the two independent branches below at once (pipeline/stages/reproduce.py).
# Issue 12: every output is `persist: true` — DVC does not delete it before running the stage. Each stage checks its
# inputs first and replaces its outputs only when it succeeded (runs are written aside and swapped in), so a failed
# `dvc repro` (e.g. `dvc repro -s metrics` with runs missing) costs no committed output. Recovery, should an output
# be lost anyway: `dvc checkout <out>` for the cached ones (the runs), `git checkout -- <out>` for the committed ones
# (metrics, tables, plots, figures, REPORT.md, the studies' outcomes.parquet and summary.json).
vars:
  - conf/pipeline.yaml

stages:
  # One stage per family: `python -m pipeline.stages.simulate_runs <run> …` simulates the family's runs of
  # conf/pipeline.yaml in one process (the runs after the first shared out to one process per CPU), each exactly as
  # `python -m pipeline.stages.simulate experiment=… controller=… progress=false` (byte-identical run folders).
  # Issue 13: the config files its runs compose are DVC params (`dvc params diff`, `dvc exp run -S
  # conf/experiment/<e>.yaml:controller.kp=2`, `dvc exp show`); an edit marks exactly the stages whose runs read the
  # file. An experiment file includes no other experiment (tests/stages/test_dvc_params.py checks the list against
  # Hydra); conf/inertia is a dependency as a whole folder (an SO(3) experiment includes one reading, defaults:
  # /inertia; an over-approximation). Issue 27: a stage per family, not per run — a run costs 0.3 s, a process and
  # DVC's bookkeeping 4.6 s; DVC's templating cannot give one stage a list of outputs, so these stages (and
  # sweep_figures, one stage for every study's figures) are written from conf/pipeline.yaml
  # (pipeline/stages/dvc_stages.py).
  # >>> written from conf/pipeline.yaml by `python -m pipeline.stages.dvc_stages` (make reproduce runs it); do not edit by hand
  simulate-s2:
    cmd: python -m pipeline.stages.simulate_runs s2_run1-agat_exact s2_run1-agat_printed s2_run1-agat_literal s2_run1-bullo_murray s2_run2-agat_exact s2_run2-agat_printed s2_run2-agat_literal s2_run2-bullo_murray
    deps:
      - pipeline/stages/simulate_runs.py
      - pipeline/stages/simulate.py
      - pipeline/stages/config.py
      - pipeline/spec.py
      - pipeline/sim
      - pipeline/families
      - pipeline/geometry
      - pipeline/control
      - conf/config.yaml
      - conf/inertia
    params:
      - conf/pipeline.yaml:
          - runs.s2_run1-agat_exact
          - runs.s2_run1-agat_printed
          - runs.s2_run1-agat_literal
          - runs.s2_run1-bullo_murray
          - runs.s2_run2-agat_exact
          - runs.s2_run2-agat_printed
          - runs.s2_run2-agat_literal
          - runs.s2_run2-bullo_murray
      - conf/experiment/s2_run1.yaml:
      - conf/experiment/s2_run2.yaml:
      - conf/controller/agat_exact.yaml:
      - conf/controller/agat_printed.yaml:
      - conf/controller/agat_literal.yaml:
      - conf/controller/bullo_murray.yaml:
      - conf/solver/dop853.yaml:
    outs:
      - results/runs/s2_run1-agat_exact:
          persist: true
      - results/runs/s2_run1-agat_printed:
          persist: true
      - results/runs/s2_run1-agat_literal:
          persist: true
      - results/runs/s2_run1-bullo_murray:
          persist: true
      - results/runs/s2_run2-agat_exact:
          persist: true
      - results/runs/s2_run2-agat_printed:
          persist: true
      - results/runs/s2_run2-agat_literal:
          persist: true
      - results/runs/s2_run2-bullo_murray:
          persist: true

  simulate-lissajous:
    cmd: python -m pipeline.stages.simulate_runs lissajous_run1-agat_exact lissajous_run1-agat_printed lissajous_run1-agat_literal lissajous_run1_flip-agat_exact lissajous_run1_flip-agat_printed lissajous_run1_flip-agat_literal lissajous_run2-agat_exact lissajous_run2-agat_printed lissajous_run2-agat_literal
    deps:
      - pipeline/stages/simulate_runs.py
      - pipeline/stages/simulate.py
      - pipeline/stages/config.py
      - pipeline/spec.py
      - pipeline/sim
      - pipeline/families
      - pipeline/geometry
      - pipeline/control
      - conf/config.yaml
      - conf/inertia
    params:
      - conf/pipeline.yaml:
          - runs.lissajous_run1-agat_exact
          - runs.lissajous_run1-agat_printed
          - runs.lissajous_run1-agat_literal
          - runs.lissajous_run1_flip-agat_exact
          - runs.lissajous_run1_flip-agat_printed
          - runs.lissajous_run1_flip-agat_literal
          - runs.lissajous_run2-agat_exact
          - runs.lissajous_run2-agat_printed
          - runs.lissajous_run2-agat_literal
      - conf/experiment/lissajous_run1.yaml:
      - conf/experiment/lissajous_run1_flip.yaml:
      - conf/experiment/lissajous_run2.yaml:
      - conf/controller/agat_exact.yaml:
      - conf/controller/agat_printed.yaml:
      - conf/controller/agat_literal.yaml:
      - conf/solver/dop853.yaml:
    outs:
      - results/runs/lissajous_run1-agat_exact:
          persist: true
      - results/runs/lissajous_run1-agat_printed:
          persist: true
      - results/runs/lissajous_run1-agat_literal:
          persist: true
      - results/runs/lissajous_run1_flip-agat_exact:
          persist: true
      - results/runs/lissajous_run1_flip-agat_printed:
          persist: true
      - results/runs/lissajous_run1_flip-agat_literal:
          persist: true
      - results/runs/lissajous_run2-agat_exact:
          persist: true
      - results/runs/lissajous_run2-agat_printed:
          persist: true
      - results/runs/lissajous_run2-agat_literal:
          persist: true

  simulate-so3:
    cmd: python -m pipeline.stages.simulate_runs so3_ic1-agat_lie so3_ic1-bullo_murray so3_ic1-bullo_murray_right so3_ic2-agat_lie so3_ic2-bullo_murray so3_ic2-bullo_murray_right so3_ic1_alt0p2-agat_lie so3_ic1_alt0p2-bullo_murray so3_ic1_alt0p2-bullo_murray_right so3_ic2_alt0p2-agat_lie so3_ic2_alt0p2-bullo_murray so3_ic2_alt0p2-bullo_murray_right
    deps:
      - pipeline/stages/simulate_runs.py
      - pipeline/stages/simulate.py
      - pipeline/stages/config.py
      - pipeline/spec.py
      - pipeline/sim
      - pipeline/families
      - pipeline/geometry
      - pipeline/control
      - conf/config.yaml
      - conf/inertia
    params:
      - conf/pipeline.yaml:
          - runs.so3_ic1-agat_lie
          - runs.so3_ic1-bullo_murray
          - runs.so3_ic1-bullo_murray_right
          - runs.so3_ic2-agat_lie
          - runs.so3_ic2-bullo_murray
          - runs.so3_ic2-bullo_murray_right
          - runs.so3_ic1_alt0p2-agat_lie
          - runs.so3_ic1_alt0p2-bullo_murray
          - runs.so3_ic1_alt0p2-bullo_murray_right
          - runs.so3_ic2_alt0p2-agat_lie
          - runs.so3_ic2_alt0p2-bullo_murray
          - runs.so3_ic2_alt0p2-bullo_murray_right
      - conf/experiment/so3_ic1.yaml:
      - conf/experiment/so3_ic2.yaml:
      - conf/experiment/so3_ic1_alt0p2.yaml:
      - conf/experiment/so3_ic2_alt0p2.yaml:
      - conf/controller/agat_lie.yaml:
      - conf/controller/bullo_murray.yaml:
      - conf/controller/bullo_murray_right.yaml:
      - conf/solver/dop853.yaml:
    outs:
      - results/runs/so3_ic1-agat_lie:
          persist: true
      - results/runs/so3_ic1-bullo_murray:
          persist: true
      - results/runs/so3_ic1-bullo_murray_right:
          persist: true
      - results/runs/so3_ic2-agat_lie:
          persist: true
      - results/runs/so3_ic2-bullo_murray:
          persist: true
      - results/runs/so3_ic2-bullo_murray_right:
          persist: true
      - results/runs/so3_ic1_alt0p2-agat_lie:
          persist: true
      - results/runs/so3_ic1_alt0p2-bullo_murray:
          persist: true
      - results/runs/so3_ic1_alt0p2-bullo_murray_right:
          persist: true
      - results/runs/so3_ic2_alt0p2-agat_lie:
          persist: true
      - results/runs/so3_ic2_alt0p2-bullo_murray:
          persist: true
      - results/runs/so3_ic2_alt0p2-bullo_murray_right:
          persist: true

  simulate-torus:
    cmd: python -m pipeline.stages.simulate_runs torus_run1-agat_exact torus_run1-agat_printed torus_run1-bullo_murray torus_run2-agat_exact torus_run2-agat_printed torus_run2-bullo_murray
    deps:
      - pipeline/stages/simulate_runs.py
      - pipeline/stages/simulate.py
      - pipeline/stages/config.py
      - pipeline/spec.py
      - pipeline/sim
      - pipeline/families
      - pipeline/geometry
      - pipeline/control
      - conf/config.yaml
      - conf/inertia
    params:
      - conf/pipeline.yaml:
          - runs.torus_run1-agat_exact
          - runs.torus_run1-agat_printed
          - runs.torus_run1-bullo_murray
          - runs.torus_run2-agat_exact
          - runs.torus_run2-agat_printed
          - runs.torus_run2-bullo_murray
      - conf/experiment/torus_run1.yaml:
      - conf/experiment/torus_run2.yaml:
      - conf/controller/agat_exact.yaml:
      - conf/controller/agat_printed.yaml:
      - conf/controller/bullo_murray.yaml:
      - conf/solver/dop853.yaml:
    outs:
      - results/runs/torus_run1-agat_exact:
          persist: true
      - results/runs/torus_run1-agat_printed:
          persist: true
      - results/runs/torus_run1-bullo_murray:
          persist: true
      - results/runs/torus_run2-agat_exact:
          persist: true
      - results/runs/torus_run2-agat_printed:
          persist: true
      - results/runs/torus_run2-bullo_murray:
          persist: true

  sweep_figures:
    cmd: python -m pipeline.stages.sweep_figures --sweep results/sweeps/s2_basin --out results/sweeps/s2_basin/figures --sweep results/sweeps/so3_basin --out results/sweeps/so3_basin/figures --sweep results/sweeps/lissajous_basin --out results/sweeps/lissajous_basin/figures --sweep results/sweeps/s2_cap_1e4 --out results/sweeps/s2_cap_1e4/figures --sweep results/sweeps/s2_cap_1e6 --out results/sweeps/s2_cap_1e6/figures --sweep results/sweeps/s2_lateral --out results/sweeps/s2_lateral/figures --sweep results/sweeps/torus_basin --out results/sweeps/torus_basin/figures --summary results/sweeps/basin_summary
    deps:
      - pipeline/stages/sweep_figures.py
      - pipeline/plots
      - pipeline/analysis/basin.py
      - results/sweeps/s2_basin/outcomes.parquet
      - results/sweeps/s2_basin/summary.json
      - results/sweeps/so3_basin/outcomes.parquet
      - results/sweeps/so3_basin/summary.json
      - results/sweeps/lissajous_basin/outcomes.parquet
      - results/sweeps/lissajous_basin/summary.json
      - results/sweeps/s2_cap_1e4/outcomes.parquet
      - results/sweeps/s2_cap_1e4/summary.json
      - results/sweeps/s2_cap_1e6/outcomes.parquet
      - results/sweeps/s2_cap_1e6/summary.json
      - results/sweeps/s2_lateral/outcomes.parquet
      - results/sweeps/s2_lateral/summary.json
      - results/sweeps/torus_basin/outcomes.parquet
      - results/sweeps/torus_basin/summary.json
    outs:
      - results/sweeps/s2_basin/figures:
          cache: false
          persist: true
      - results/sweeps/so3_basin/figures:
          cache: false
          persist: true
      - results/sweeps/lissajous_basin/figures:
          cache: false
          persist: true
      - results/sweeps/s2_cap_1e4/figures:
          cache: false
          persist: true
      - results/sweeps/s2_cap_1e6/figures:
          cache: false
          persist: true
      - results/sweeps/s2_lateral/figures:
          cache: false
          persist: true
      - results/sweeps/torus_basin/figures:
          cache: false
          persist: true
      - results/sweeps/basin_summary.pdf:
          cache: false
          persist: true
      - results/sweeps/basin_summary.png:
          cache: false
          persist: true
  # <<< written from conf/pipeline.yaml

  metrics:
    cmd: python -m pipeline.stages.metrics --prune
    deps:
      - pipeline/stages/metrics.py
      - pipeline/analysis/run_metrics.py
      - pipeline/plots/tables.py
      - pipeline/plots/labels.py
      - results/runs
    params:
      - conf/pipeline.yaml:
          - runs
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
      - pipeline/stages/paper.py   # read_map: the paper-sized panels are drawn only where conf/paper.yaml shows them
      - pipeline/plots
      - conf/paper.yaml
      - results/runs
    params:
      - conf/pipeline.yaml:
          - runs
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
        - conf/experiment   # the study's experiment and laws are named inside the sweep file: whole folders
        - conf/controller
        - conf/inertia
      params:
        - conf/sweep/${key}.yaml:
      outs:
        - results/sweeps/${key}/outcomes.parquet:   # committed (≈ 0.03–0.4 MB a study): a fresh clone has the study
            cache: false                            # up to date; `dvc repro -f sweep@<study>` runs it again
            persist: true
      metrics:
        - results/sweeps/${key}/summary.json:
            cache: false
            persist: true

  # Issue 26: each law at its own best gains — NSGA-II on Hydra's Optuna sweeper over the gains of conf/tune/<family>.yaml
  # (its experiments × laws, a fixed seed, trials in one process), Pareto fronts of ∫e dt against ∫|u|² dt with
  # hypervolume and the verdict between the proposed law's front and each Bullo–Murray law's. 3–4 min on one core
  # (1000 trials; a forced repro writes the same bytes).
  tune:
    cmd: python -m pipeline.stages.tune
    deps:
      - pipeline/stages/tune.py
      - pipeline/stages/config.py
      - pipeline/spec.py
      - pipeline/sim
      - pipeline/families
      - pipeline/geometry
      - pipeline/control
      - pipeline/analysis/tuning.py
      - pipeline/plots/tuning.py
      - pipeline/plots/labels.py
      - pipeline/plots/style.py
      - conf/experiment   # the experiments and laws are named inside the tune files: whole folders
      - conf/controller
      - conf/inertia
      - conf/solver
    params:
      - conf/tuning.yaml:
      - conf/tune/so3.yaml:
      - conf/tune/s2.yaml:
    outs:
      - results/tune:
          cache: false
          persist: true

  report:
    cmd: python -m pipeline.stages.report
    deps:
      - pipeline/stages/report.py
      - pipeline/analysis/claims.py
      - pipeline/analysis/quotes.py
      - pipeline/analysis/basin.py
      - pipeline/analysis/run_metrics.py
      - pipeline/plots/labels.py
      - results/metrics.json
      - results/tables
      - figures
      - ERRATA.md
      - results/runs
      - results/sweeps  # every study conf/pipeline.yaml lists (the report reads their summaries, figures and outcome tables: s2_lateral row by row against s2_basin)
      - results/tune  # the tuned fronts (their summaries: the claim on tuned gains)
    outs:
      - results/REPORT.md:
          cache: false
          persist: true
      - results/observations.json:
          cache: false
          persist: true

  # The paper rebuilt (issue 16): its source (committed copy in paper/source/) with every empty \includegraphics
  # filled from figures/ (map: conf/paper.yaml), and its PDF where pdflatex is installed (without TeX the
  # stage keeps the committed PDF and says how to get TeX; it never needs root).
  paper:
    cmd: python -m pipeline.stages.paper
    deps:
      - pipeline/stages/paper.py
      - conf/paper.yaml
      - paper/source/almost-global-tracking.tex
      - figures
      - results/sweeps/basin_summary.pdf   # conf/paper.yaml `added`: the basin summary (stage sweep_figures)
    outs:
      - paper/almost-global-tracking.tex:
          cache: false
          persist: true
      - paper/almost-global-tracking.pdf:
          cache: false
          persist: true
      - paper/figures:
          cache: false
          persist: true
      - paper/provenance.json:
          cache: false
          persist: true

# Issue 13: `dvc plots show` / `dvc plots diff <rev>` draw the tracking error and |u| of every run as two separate
# log-scaled plots (template .dvc/plots/log_y.json; data: results/plots/<series>/<run>.csv of the metrics stage).
plots:
  - results/plots/error:
      template: log_y
      x: t
      y: error
      x_label: t [s]
      y_label: tracking error [rad]
  - results/plots/u_norm:
      template: log_y
      x: t
      y: u_norm
      x_label: t [s]
      y_label: "|u|"
  # The figures as images (`dvc plots diff` shows each PNG of two revisions side by side). Only the PNGs are listed:
  # DVC renders images and data series, and names every other file (the PDF beside each PNG) a load failure; a
  # declared folder would declare its PDFs too. tests/stages/test_dvc_plots.py checks this list against the PNGs the
  # figures and sweep_figures stages wrote and prints the lines to add or remove.
  - figures/lissajous_curve.png
  - figures/lissajous_run1-agat_exact_coordinates.png
  - figures/lissajous_run1-agat_exact_error_effort.png
  - figures/lissajous_run1-agat_exact_lissajous3d.png
  - figures/lissajous_run1-agat_exact_panel_x.png
  - figures/lissajous_run1-agat_exact_panel_y.png
  - figures/lissajous_run1-agat_exact_panel_z.png
  - figures/lissajous_run1-agat_literal_coordinates.png
  - figures/lissajous_run1-agat_literal_error_effort.png
  - figures/lissajous_run1-agat_literal_lissajous3d.png
  - figures/lissajous_run1-agat_printed_coordinates.png
  - figures/lissajous_run1-agat_printed_error_effort.png
  - figures/lissajous_run1-agat_printed_lissajous3d.png
  - figures/lissajous_run1_compare.png
  - figures/lissajous_run1_flip-agat_exact_coordinates.png
  - figures/lissajous_run1_flip-agat_exact_error_effort.png
  - figures/lissajous_run1_flip-agat_exact_lissajous3d.png
  - figures/lissajous_run1_flip-agat_literal_coordinates.png
  - figures/lissajous_run1_flip-agat_literal_error_effort.png
  - figures/lissajous_run1_flip-agat_literal_lissajous3d.png
  - figures/lissajous_run1_flip-agat_printed_coordinates.png
  - figures/lissajous_run1_flip-agat_printed_error_effort.png
  - figures/lissajous_run1_flip-agat_printed_lissajous3d.png
  - figures/lissajous_run1_flip_compare.png
  - figures/lissajous_run2-agat_exact_coordinates.png
  - figures/lissajous_run2-agat_exact_error_effort.png
  - figures/lissajous_run2-agat_exact_lissajous3d.png
  - figures/lissajous_run2-agat_exact_panel_x.png
  - figures/lissajous_run2-agat_exact_panel_y.png
  - figures/lissajous_run2-agat_exact_panel_z.png
  - figures/lissajous_run2-agat_literal_coordinates.png
  - figures/lissajous_run2-agat_literal_error_effort.png
  - figures/lissajous_run2-agat_literal_lissajous3d.png
  - figures/lissajous_run2-agat_printed_coordinates.png
  - figures/lissajous_run2-agat_printed_error_effort.png
  - figures/lissajous_run2-agat_printed_lissajous3d.png
  - figures/lissajous_run2_compare.png
  - figures/s2_run1-agat_exact_coordinates.png
  - figures/s2_run1-agat_exact_error_effort.png
  - figures/s2_run1-agat_exact_panel_3d_front.png
  - figures/s2_run1-agat_exact_panel_3d_oblique.png
  - figures/s2_run1-agat_exact_panel_3d_top.png
  - figures/s2_run1-agat_exact_panel_x.png
  - figures/s2_run1-agat_exact_panel_y.png
  - figures/s2_run1-agat_exact_panel_z.png
  - figures/s2_run1-agat_exact_sphere3d.png
  - figures/s2_run1-agat_literal_coordinates.png
  - figures/s2_run1-agat_literal_error_effort.png
  - figures/s2_run1-agat_literal_sphere3d.png
  - figures/s2_run1-agat_printed_coordinates.png
  - figures/s2_run1-agat_printed_error_effort.png
  - figures/s2_run1-agat_printed_sphere3d.png
  - figures/s2_run1-bullo_murray_coordinates.png
  - figures/s2_run1-bullo_murray_error_effort.png
  - figures/s2_run1-bullo_murray_sphere3d.png
  - figures/s2_run1_compare.png
  - figures/s2_run2-agat_exact_coordinates.png
  - figures/s2_run2-agat_exact_error_effort.png
  - figures/s2_run2-agat_exact_panel_3d_front.png
  - figures/s2_run2-agat_exact_panel_3d_oblique.png
  - figures/s2_run2-agat_exact_panel_3d_top.png
  - figures/s2_run2-agat_exact_panel_x.png
  - figures/s2_run2-agat_exact_panel_y.png
  - figures/s2_run2-agat_exact_panel_z.png
  - figures/s2_run2-agat_exact_sphere3d.png
  - figures/s2_run2-agat_literal_coordinates.png
  - figures/s2_run2-agat_literal_error_effort.png
  - figures/s2_run2-agat_literal_sphere3d.png
  - figures/s2_run2-agat_printed_coordinates.png
  - figures/s2_run2-agat_printed_error_effort.png
  - figures/s2_run2-agat_printed_sphere3d.png
  - figures/s2_run2-bullo_murray_coordinates.png
  - figures/s2_run2-bullo_murray_error_effort.png
  - figures/s2_run2-bullo_murray_sphere3d.png
  - figures/s2_run2_compare.png
  - figures/s2_run2_transport_maps.png
  - figures/so3_ic1-agat_lie_error_effort.png
  - figures/so3_ic1-bullo_murray_error_effort.png
  - figures/so3_ic1-bullo_murray_right_error_effort.png
  - figures/so3_ic1_alt0p2-agat_lie_error_effort.png
  - figures/so3_ic1_alt0p2-bullo_murray_error_effort.png
  - figures/so3_ic1_alt0p2-bullo_murray_right_error_effort.png
  - figures/so3_ic1_alt0p2_compare.png
  - figures/so3_ic1_alt0p2_effort.png
  - figures/so3_ic1_alt0p2_entries.png
  - figures/so3_ic1_compare.png
  - figures/so3_ic1_d1E_field.png
  - figures/so3_ic1_effort.png
  - figures/so3_ic1_entries.png
  - figures/so3_ic1_panel_R11.png
  - figures/so3_ic1_panel_R12.png
  - figures/so3_ic1_panel_effort.png
  - figures/so3_ic2-agat_lie_error_effort.png
  - figures/so3_ic2-bullo_murray_error_effort.png
  - figures/so3_ic2-bullo_murray_right_error_effort.png
  - figures/so3_ic2_alt0p2-agat_lie_error_effort.png
  - figures/so3_ic2_alt0p2-bullo_murray_error_effort.png
  - figures/so3_ic2_alt0p2-bullo_murray_right_error_effort.png
  - figures/so3_ic2_alt0p2_compare.png
  - figures/so3_ic2_alt0p2_effort.png
  - figures/so3_ic2_alt0p2_entries.png
  - figures/so3_ic2_compare.png
  - figures/so3_ic2_effort.png
  - figures/so3_ic2_entries.png
  - figures/so3_ic2_panel_effort.png
  - figures/torus_run1-agat_exact_angles.png
  - figures/torus_run1-agat_exact_coordinates.png
  - figures/torus_run1-agat_exact_error_effort.png
  - figures/torus_run1-agat_exact_torus3d.png
  - figures/torus_run1-agat_printed_angles.png
  - figures/torus_run1-agat_printed_coordinates.png
  - figures/torus_run1-agat_printed_error_effort.png
  - figures/torus_run1-agat_printed_torus3d.png
  - figures/torus_run1-bullo_murray_angles.png
  - figures/torus_run1-bullo_murray_coordinates.png
  - figures/torus_run1-bullo_murray_error_effort.png
  - figures/torus_run1-bullo_murray_torus3d.png
  - figures/torus_run1_compare.png
  - figures/torus_run2-agat_exact_angles.png
  - figures/torus_run2-agat_exact_coordinates.png
  - figures/torus_run2-agat_exact_error_effort.png
  - figures/torus_run2-agat_exact_torus3d.png
  - figures/torus_run2-agat_printed_angles.png
  - figures/torus_run2-agat_printed_coordinates.png
  - figures/torus_run2-agat_printed_error_effort.png
  - figures/torus_run2-agat_printed_torus3d.png
  - figures/torus_run2-bullo_murray_angles.png
  - figures/torus_run2-bullo_murray_coordinates.png
  - figures/torus_run2-bullo_murray_error_effort.png
  - figures/torus_run2-bullo_murray_torus3d.png
  - figures/torus_run2_compare.png
  - results/sweeps/basin_summary.png
  - results/sweeps/lissajous_basin/figures/lissajous_basin_basin.png
  - results/sweeps/lissajous_basin/figures/lissajous_basin_breakdown_on_L.png
  - results/sweeps/lissajous_basin/figures/lissajous_basin_peak_u.png
  - results/sweeps/s2_basin/figures/s2_basin_basin.png
  - results/sweeps/s2_basin/figures/s2_basin_grid_bullo_murray.png
  - results/sweeps/s2_basin/figures/s2_basin_peak_u.png
  - results/sweeps/s2_cap_1e4/figures/s2_cap_1e4_basin.png
  - results/sweeps/s2_cap_1e4/figures/s2_cap_1e4_peak_u.png
  - results/sweeps/s2_cap_1e6/figures/s2_cap_1e6_basin.png
  - results/sweeps/s2_cap_1e6/figures/s2_cap_1e6_peak_u.png
  - results/sweeps/s2_cap_1e8/figures/s2_cap_1e8_basin.png
  - results/sweeps/s2_cap_1e8/figures/s2_cap_1e8_peak_u.png
  - results/sweeps/s2_lateral/figures/s2_lateral_basin.png
  - results/sweeps/s2_lateral/figures/s2_lateral_peak_u.png
  - results/sweeps/so3_basin/figures/so3_basin_basin.png
  - results/sweeps/so3_basin/figures/so3_basin_grid_agat_lie.png
  - results/sweeps/so3_basin/figures/so3_basin_grid_bullo_murray.png
  - results/sweeps/so3_basin/figures/so3_basin_grid_bullo_murray_right.png
  - results/sweeps/so3_basin/figures/so3_basin_peak_u.png
  - results/sweeps/torus_basin/figures/torus_basin_basin.png
  - results/sweeps/torus_basin/figures/torus_basin_peak_u.png
  - results/tune/s2_run1/fronts.png
  - results/tune/s2_run2/fronts.png
  - results/tune/so3_ic1/fronts.png
  - results/tune/so3_ic2/fronts.png

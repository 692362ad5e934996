"""The DVC stages and the command-line boundary — the only modules that read configs or files and write results.

    python -m pipeline.stages.simulate   one run (Hydra app; conf/config.yaml)
    python -m pipeline.stages.sweep      a basin study (Hydra app; conf/study.yaml)
    python -m pipeline.stages.metrics    results/runs → results/metrics.json, tables, plot CSVs
    python -m pipeline.stages.figures    results/runs → figures/
    python -m pipeline.stages.sweep_figures   results/sweeps/<name> → its figures
    python -m pipeline.stages.report     results → results/REPORT.md
    python -m pipeline.stages.bench_report    make bench's summary

Helpers: ``config`` (Hydra schema and the compose → typed spec boundary), ``cli`` (one-line errors, exit status 2),
``io`` (atomic writes), ``results`` (reading runs), ``provenance``. May import everything below: families, plots,
analysis, sim, control, geometry, spec. A stage holds no math: it reads, calls the library, writes.
"""

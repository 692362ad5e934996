# The paper's runs: read by dvc.yaml (stage simulate, foreach) and by the metrics / figures / report stages.
# Add a run here (and its experiment/controller configs) and `make reproduce` picks it up.
runs:
  s2_run1-agat_exact: {experiment: s2_run1, controller: agat_exact}
  s2_run1-agat_printed: {experiment: s2_run1, controller: agat_printed}
  s2_run2-agat_exact: {experiment: s2_run2, controller: agat_exact}
  s2_run2-agat_printed: {experiment: s2_run2, controller: agat_printed}
  lissajous_run1-agat_exact: {experiment: lissajous_run1, controller: agat_exact}
  lissajous_run1-agat_printed: {experiment: lissajous_run1, controller: agat_printed}
  lissajous_run2-agat_exact: {experiment: lissajous_run2, controller: agat_exact}
  lissajous_run2-agat_printed: {experiment: lissajous_run2, controller: agat_printed}
  so3_ic1-agat_lie: {experiment: so3_ic1, controller: agat_lie}
  so3_ic1-bullo_murray: {experiment: so3_ic1, controller: bullo_murray}
  so3_ic2-agat_lie: {experiment: so3_ic2, controller: agat_lie}
  so3_ic2-bullo_murray: {experiment: so3_ic2, controller: bullo_murray}
  so3_ic1_alt0p2-agat_lie: {experiment: so3_ic1_alt0p2, controller: agat_lie}
  so3_ic1_alt0p2-bullo_murray: {experiment: so3_ic1_alt0p2, controller: bullo_murray}
  so3_ic2_alt0p2-agat_lie: {experiment: so3_ic2_alt0p2, controller: agat_lie}
  so3_ic2_alt0p2-bullo_murray: {experiment: so3_ic2_alt0p2, controller: bullo_murray}

# The basin studies (issue 6) run by dvc.yaml (stages sweep, sweep_figures, foreach): a study config in conf/sweep/,
# and the overrides that keep `make reproduce` fast (the full study: sweep.n=10000).
sweeps:
  s2_basin:
    args: sweep.n=40 sweep.max_steps=20000 sweep.grid.n=8 "sweep.grid.kp=[1.0,10.0]" "sweep.grid.f_diss=[-1.0,-10.0]"
  so3_basin:
    args: sweep.n=100 sweep.grid.n=20

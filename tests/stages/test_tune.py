"""The tune stage (issue 26) on a toy budget: one experiment, two laws, a few trials of a 1 s horizon through Hydra's
Optuna sweeper. Checked: the files it writes; that each trial's objectives are those of the run its gains name,
recomputed independently here (a plain Hydra composition of the run config with the gains as overrides, simulated
through the library); the paper's gains as the point of the unmodified experiment; the same bytes on a second run;
bad input refused before anything is written."""
from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from pipeline.stages import tune

TOY = ["so3", "tune.experiments=[so3_ic1]", "tune.laws=[agat_lie,bullo_murray]", "hydra.sweeper.n_trials=4",
       "hydra.sweeper.sampler.population_size=2", "horizon=1.0"]


def _direct(law: str, overrides: list[str]) -> tuple[float, float, str]:
    """(∫e dt, ∫|u|² dt, status) of `experiment=so3_ic1 controller=<law>` with ``overrides`` on the simulate app's
    config, at the toy's horizon and output grid and the tune file's cap — composed and run without the tune stage."""
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    from pipeline import families
    from pipeline.stages.cli import CONF_DIR
    from pipeline.stages.config import run_spec, to_plain

    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        plain = to_plain(compose("config", overrides=["experiment=so3_ic1", f"controller={law}", "horizon=1.0",
                                                      "output_dt=0.01", "controller.u_max=20.0", *overrides]))
    GlobalHydra.instance().clear()
    sim = families.run(run_spec(plain), twin=False)
    t, e = sim.columns["t"], sim.columns["error"]
    return float(np.trapezoid(e, t)), sim.result.u_l2sq, sim.result.status


@pytest.fixture(scope="module")
def toy(tmp_path_factory):
    root = tmp_path_factory.mktemp("tune")
    out = tune.run([*TOY, f"results_dir={root}"])
    return root, out


def test_the_stage_writes_trials_fronts_summary_and_figure(toy):
    _, out = toy
    folder = out / "so3_ic1"
    assert sorted(p.name for p in folder.iterdir()) == sorted(
        ["trials_agat_lie.csv", "trials_bullo_murray.csv", "pareto.csv", "summary.json", "fronts.png", "fronts.pdf"])
    assert not [p for p in out.rglob("*") if p.name.startswith(".")]  # the sweep's temporary folders are gone
    summary = json.loads((folder / "summary.json").read_text())
    assert set(summary["laws"]) == {"agat_lie", "bullo_murray"}
    assert summary["reference_point"] == [10.0, 200.0]
    for law, rec in summary["laws"].items():
        trials = pd.read_csv(folder / f"trials_{law}.csv")
        assert len(trials) == rec["n_trials"] == 4
        assert rec["front_size"] == int(trials["on_front"].sum()) > 0
        assert rec["optuna_front_agrees"]  # the sweeper's own Pareto set is ours
        assert rec["sweeper"]["sampler"]["_target_"] == "optuna.samplers.NSGAIISampler"
        assert rec["hypervolume"] > 0
    assert summary["provenance"]["packages"]["optuna"] == "2.10.1"  # the optimiser's version recorded
    assert set(summary["verdicts"]) == {"agat_lie_vs_bullo_murray"}
    assert summary["verdicts"]["agat_lie_vs_bullo_murray"]["verdict"] in ("a", "b", "cross", "equal")
    pareto = pd.read_csv(folder / "pareto.csv")
    assert set(pareto["law"]) == {"agat_lie", "bullo_murray"}


def test_each_trial_scores_the_run_its_gains_name(toy):
    """The objectives in the trials table equal those of an independent run of the same gains."""
    _, out = toy
    for law in ("agat_lie", "bullo_murray"):
        trials = pd.read_csv(out / "so3_ic1" / f"trials_{law}.csv")
        for _, row in trials.iloc[:2].iterrows():
            p = [row[f"p_{i}"] for i in (1, 2, 3)]
            f = [row[f"f_diss_{i}"] for i in (1, 2, 3)]
            iae, u2, status = _direct(law, [f"controller.p=[{','.join(map(repr, p))}]",
                                            f"controller.f_diss=[{','.join(map(repr, f))}]"])
            assert status == row["status"]
            # the CSV keeps 10 significant digits
            assert row["iae"] == pytest.approx(iae, rel=1e-8) and row["u_l2sq"] == pytest.approx(u2, rel=1e-8)


def test_the_paper_point_is_the_unmodified_experiment(toy):
    _, out = toy
    summary = json.loads((out / "so3_ic1" / "summary.json").read_text())
    paper = summary["laws"]["bullo_murray"]["paper_gains"]
    assert paper["gains"] == {"kp": 1.0, "p": [4.0, 4.5, 4.2], "f_diss": [-3.5, -3.5, -3.7]}
    iae, u2, _ = _direct("bullo_murray", [])
    assert paper["iae"] == pytest.approx(iae, rel=1e-12) and paper["u_l2sq"] == pytest.approx(u2, rel=1e-12)


def test_a_second_run_writes_the_same_bytes(toy, tmp_path, monkeypatch):
    """… in one process, where the first shared its two studies out to forked workers (the CPUs of this machine,
    ``io.workers``), and removes what an interrupted run left aside (its staged folder, never swapped in)."""
    _, out = toy
    stale = tmp_path / ".agat-tmp-tune@abcd1234"
    (stale / "so3_ic1").mkdir(parents=True)
    monkeypatch.setenv("AGAT_WORKERS", "1")
    again = tune.run([*TOY, f"results_dir={tmp_path}"])
    assert not stale.exists()
    for name in ("trials_agat_lie.csv", "trials_bullo_murray.csv", "pareto.csv", "fronts.png"):
        assert (again / "so3_ic1" / name).read_bytes() == (out / "so3_ic1" / name).read_bytes(), name
    a, b = (json.loads((d / "so3_ic1" / "summary.json").read_text()) for d in (out, again))
    for s in (a, b):
        for rec in s["laws"].values():
            rec["config"].pop("results_dir")
    assert a == b


def test_an_unknown_search_space_is_refused_before_anything_is_written(tmp_path):
    from pipeline.spec import ConfigError

    with pytest.raises(ConfigError, match="tune"):
        tune.run(["nosuch", f"results_dir={tmp_path}"])
    with pytest.raises(ConfigError, match="tune.gains"):
        tune.run([*TOY, "+tune.gains.q_1=2.0", f"results_dir={tmp_path}"])
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("AGAT_WORKERS", "two")
        with pytest.raises(ConfigError, match="AGAT_WORKERS = 'two': expected a number of processes"):
            tune.run([*TOY, f"results_dir={tmp_path}"])
    assert list(tmp_path.iterdir()) == []


def test_compare_outputs_gives_epsilon_one_for_identical_outputs(toy, capsys):
    _, out = toy
    cmp = tune.compare_outputs(out, out)
    assert set(cmp["so3_ic1"]) == {"agat_lie", "bullo_murray"}
    for rec in cmp["so3_ic1"].values():
        assert rec["eps_ab"] == pytest.approx(1.0) and rec["eps_ba"] == pytest.approx(1.0)
    tune.cli(["--compare", str(out), str(out)])
    assert json.loads(capsys.readouterr().out) == json.loads(json.dumps(cmp))

"""Bad input gets one clear line on stderr naming the key and the value, exit status 2, and nothing written.

Table-driven over the command-line boundary of the stages (in-process, through the same ``run_hydra`` entry point
``python -m pipeline.stages.simulate`` uses)."""
import sys

import pytest

from pipeline.stages import figures, metrics, report, simulate
from pipeline.stages.cli import run_hydra

CASES = [
    # (overrides, text that must appear in the message)
    (["experiment=nope"], "experiment = 'nope'"),
    (["controller=foo"], "controller = 'foo'"),
    (["solver=rk4"], "solver = 'rk4'"),
    (["experiment=s2_run2", "initial_state_policy=strict"], "experiment.system.v0 = [1.0, 2.0, 2.0]"),
    (["initial_state_policy=strict", "experiment.system.q0=[0,0,2]"], "experiment.system.q0 = [0.0, 0.0, 2.0]"),
    (["controller.kp=0"], "controller.kp = 0.0"),
    (["controller.kp=-2"], "controller.kp = -2.0"),
    (["controller.f_diss=1"], "controller.f_diss = 1"),
    (["horizon=0"], "horizon = 0.0"),
    (["horizon=-1"], "horizon = -1.0"),
    (["output_dt=0"], "output_dt = 0.0"),
    (["output_dt=100"], "output_dt = 100.0"),
    (["solver.rtol=0"], "solver.rtol = 0.0"),
    (["solver.atol=-1"], "solver.atol = -1.0"),
    (["controller.u_max=0"], "controller.u_max = 0.0"),
    (["experiment.system.v0=[1,2]"], "experiment.system.v0 = [1, 2]"),
    (["experiment.reference.u=[1,2,3,4]"], "experiment.reference.u = [1, 2, 3, 4]"),
    (["controller.kp=nan"], "controller.kp = nan"),
    (["horizon=inf"], "horizon = inf"),
    (["experiment.system.q0=[0,nan,1]"], "experiment.system.q0[1] = nan"),
    (["controller.kp=abc"], "controller.kp"),
    # SO(3): an initial rotation with det −1 is refused even under project; a rounded one only under strict
    (["experiment=so3_ic1", "controller=agat_lie", "experiment.system.R0=[[1,0,0],[0,1,0],[0,0,-1]]"],
     "experiment.system.R0 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]]: det = -1"),
    (["experiment=so3_ic2", "controller=agat_lie", "initial_state_policy=strict"], "experiment.system.R0 = "),
    (["experiment=so3_ic1", "controller=agat_lie", "inertia.matrix=[[4,1,1],[1,5,0.2],[1,2,6.3]]"],
     "inertia.matrix = [[4, 1, 1], [1, 5, 0.2], [1, 2, 6.3]]: not symmetric"),
    (["experiment=so3_ic1", "controller=agat_lie", "inertia.matrix=[[1,0,0],[0,-1,0],[0,0,1]]"],
     "not positive definite"),
    (["experiment=so3_ic1", "controller=agat_lie", "controller.p=[4,4.5]"], "controller.p = [4.0, 4.5]"),
    (["experiment=s2_run1", "controller=agat_lie"], "controller = 'agat_lie'"),
    (["controller.nokey=1"], "nokey"),
]


@pytest.mark.parametrize("overrides, expected", CASES, ids=[" ".join(c[0]) for c in CASES])
def test_simulate_refuses_bad_input_with_one_line_and_exit_2(overrides, expected, tmp_path, capsys, monkeypatch):
    argv = [*overrides, f"results_dir={tmp_path / 'results'}"]
    monkeypatch.setattr(sys, "argv", ["pipeline.stages.simulate", *argv])
    with pytest.raises(SystemExit) as exit_:
        run_hydra(simulate.main, argv, validate=simulate.validate)
    assert exit_.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "\n" not in err, err
    assert expected in err, err
    assert "Traceback" not in err
    assert not (tmp_path / "results").exists(), "bad input must not write anything"


@pytest.mark.parametrize("stage", [metrics, figures])
def test_metrics_and_figures_before_any_simulation_exit_2_with_a_hint(stage, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "conf").mkdir()
    (tmp_path / "conf" / "pipeline.yaml").write_text("runs:\n  s2_run1-agat_exact: {}\n")
    assert stage.main(["--results", str(tmp_path / "results")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "no finished simulation" in err and "\n" not in err
    assert not (tmp_path / "results").exists()


def test_report_before_metrics_exits_2(tmp_path, capsys):
    assert report.main(["--results", str(tmp_path)]) == 2
    assert "metrics.json" in capsys.readouterr().err

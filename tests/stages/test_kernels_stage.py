"""The kernel warm-up (pipeline.stages.kernels): it reads the loops the pipeline uses from conf/pipeline.yaml (every
paper run's experiment × controller, every basin study's laws, marked as batch), deals the families out to the
processes by their measured compile times, the integrator's on the first, and stamps a complete cache so the next call returns at once."""
import json

import yaml

from pipeline.stages import kernels

from ..conftest import REPO


def test_items_are_the_pipelines_runs_and_study_laws():
    items = kernels.pipeline_items(REPO / "conf" / "pipeline.yaml")
    pipe = yaml.safe_load((REPO / "conf" / "pipeline.yaml").read_text())
    runs = {(v["experiment"], v["controller"]) for v in pipe["runs"].values()}
    got = {(e, c) for fam in items.values() for e, c, _ in fam}
    assert runs <= got
    for name in pipe["sweeps"]:
        sweep = yaml.safe_load((REPO / "conf" / "sweep" / f"{name}.yaml").read_text())
        for law in sweep["laws"]:
            assert any((e, c, b) == (sweep["experiment"], law, True) for fam in items.values() for e, c, b in fam)
    assert set(items) >= {"s2", "lissajous", "so3"}
    for fam, rows in items.items():  # the family is the experiment file's manifold
        for e, _, _ in rows:
            node = yaml.safe_load((REPO / "conf" / "experiment" / f"{e}.yaml").read_text())["experiment"]
            assert node["manifold"] == fam


def test_deal_balances_compile_weights_and_gives_every_family_once(monkeypatch):
    monkeypatch.setitem(kernels.COMPILE_SECONDS, "integrator", 16.0)
    fams = {"a": [("e", "c1", False), ("e", "c2", False), ("e", "c3", False), ("e", "c4", False)],
            "b": [("f", "c1", True), ("g", "c1", False)], "c": [("h", "c1", False), ("h", "c2", True)]}
    groups = kernels.deal(fams, 2)
    assert sorted(f for g in groups for f in g) == ["a", "b", "c"]
    # unmeasured families weigh SECONDS_PER_LOOP a loop (a 16 s, c 8 s, b 4 s): a to the second process (the first
    # holds the integrator's 16 s), c to the first (a tie goes to the first), b to the second (24 s against 20 s)
    assert groups == [["c"], ["a", "b"]]
    assert kernels.deal(fams, 1) == [["a", "c", "b"]]
    monkeypatch.undo()
    # the pipeline's families by their measured weights: greedy largest-first keeps Graham's bound for m = 2
    # processes, makespan <= (4/3 - 1/(3m)) x the best split, found here by trying every split
    pipe = kernels.pipeline_items(REPO / "conf" / "pipeline.yaml")
    w = {f: kernels.weight(f, pipe[f]) for f in pipe}
    first = kernels.COMPILE_SECONDS["integrator"]
    loads = [sum(w[f] for f in g) for g in kernels.deal(pipe, 2)]
    loads[0] += first
    names = sorted(w)
    best = min(max(first + sum(w[f] for k, f in enumerate(names) if mask >> k & 1),
                   sum(w[f] for k, f in enumerate(names) if not mask >> k & 1)) for mask in range(2 ** len(names)))
    assert max(loads) <= (4 / 3 - 1 / 6) * best, (loads, best)


def test_a_stamped_cache_returns_at_once(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    stamp = kernels.stamp_path(REPO / "conf" / "pipeline.yaml")
    stamp.write_text(json.dumps({}))
    assert kernels.main([]) == 0
    assert "is complete" in capsys.readouterr().out
    assert kernels.main(["--jobs", "0"]) == 2

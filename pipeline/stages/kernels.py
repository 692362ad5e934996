"""Compile — or load from numba's on-disk cache — every kernel the pipeline uses, in parallel processes, before the DVC
stages run (``make reproduce`` and ``make test`` call it; it writes nothing but the cache):

    python -m pipeline.stages.kernels             # one process per CPU
    python -m pipeline.stages.kernels --jobs 1

What the pipeline uses is read from ``conf/pipeline.yaml``: each paper run's closed loop (its C-callable functions and
the row kernels of its observables) and each basin study's laws, plus the integrator itself (single runs and
batches, DOP853). The families are dealt out to the processes (greedily, the heaviest first, by their measured
compile times ``COMPILE_SECONDS``; the first process also compiles the integrator); they share the cache directory of
this checkout's kernel sources (``pipeline._numba_cache_dir``). A cold compile costs about as much CPU time as
compiling in the stages would, but on both cores at once; once a cache directory is complete, a stamp in it makes the
next call return at once.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
import time
from pathlib import Path

from .results import REPO, BadInput, fail, pipeline_config

COMPILE_SECONDS = {"integrator": 22.0, "lissajous": 22.0, "s2": 19.5, "torus": 13.5, "so3": 8.5}
"""Cold compile time of the integrator (single runs and batches) and of each family's loops of conf/pipeline.yaml, in
seconds of one core (``_warm`` in one process, in a cold cache: ``tests/benchmarks/compile_profile.py``).
They deal the work out to the processes; the loop count alone put the integrator, L and the torus (50 s) beside S²
and SO(3) (30 s)."""
SECONDS_PER_LOOP = 4.0
"""The weight per distinct loop of a family not in ``COMPILE_SECONDS`` (a new manifold, until it is measured)."""


def pipeline_items(pipeline_yaml: Path) -> dict[str, list[tuple[str, str, bool]]]:
    """family → [(experiment, controller, batch)] for the paper runs and the basin studies' laws of conf/pipeline.yaml
    (batch: the law also runs in a basin study). The family comes from the experiment file's ``manifold``."""
    import yaml

    conf = pipeline_yaml.parent
    pipe = pipeline_config(pipeline_yaml)  # its names checked: each becomes a path below conf/
    items: dict[tuple[str, str], bool] = {}
    for entry in (pipe.get("runs") or {}).values():
        items.setdefault((entry["experiment"], entry["controller"]), False)
    for name in pipe.get("sweeps") or {}:
        sweep = yaml.safe_load((conf / "sweep" / f"{name}.yaml").read_text()) or {}
        for law in sweep.get("laws") or []:
            items[(sweep["experiment"], law)] = True
    out: dict[str, list] = {}
    for (experiment, controller), batch in sorted(items.items()):
        node = yaml.safe_load((conf / "experiment" / f"{experiment}.yaml").read_text()) or {}
        family = (node.get("experiment") or node).get("manifold", "?")
        out.setdefault(family, []).append((experiment, controller, batch))
    return out


def weight(family: str, items: list) -> float:
    """A family's compile weight (``COMPILE_SECONDS``, else ``SECONDS_PER_LOOP`` per distinct loop)."""
    return COMPILE_SECONDS.get(family, SECONDS_PER_LOOP * len({c for _, c, _ in items}))


def deal(families: dict[str, list], jobs: int) -> list[list[str]]:
    """The families dealt out to ``jobs`` processes, greedily, the heaviest first (``weight``), each to the process with
    the least work so far; the first process also compiles the integrator (``COMPILE_SECONDS["integrator"]``)."""
    loads = [COMPILE_SECONDS["integrator"]] + [0.0] * (jobs - 1)
    out: list[list[str]] = [[] for _ in range(jobs)]
    for fam in sorted(families, key=lambda f: (-weight(f, families[f]), f)):
        i = loads.index(min(loads))
        out[i].append(fam)
        loads[i] += weight(fam, families[fam])
    return [o for o in out if o] or [[]]


def group_seconds(families: dict[str, list], groups: list[list[str]]) -> list[float]:
    """The cold compile time ``deal`` expects of each process (``weight``; the first's with the integrator's)."""
    return [sum(weight(f, families[f]) for f in g) + (COMPILE_SECONDS["integrator"] if i == 0 else 0.0)
            for i, g in enumerate(groups)]


def _warm(args: tuple) -> dict:
    """One process: compile (or load) every loop of its families (C functions, the batch API its observables use),
    then the integrator if asked, with the first of those loops (single run and batch) — so that the integrator
    compiles in one process only. Returns the items done, the seconds in all and per family (``"integrator"`` for
    the integrator: ``COMPILE_SECONDS`` is this, measured in a cold cache, ``tests/benchmarks/compile_profile.py``)."""
    import warnings

    import numpy as np
    from hydra import compose, initialize_config_dir

    from .. import families
    from .config import run_spec, to_plain

    family_items, conf_dir, integrator = args
    started = time.perf_counter()
    done: list[str] = []
    per: dict[str, float] = {}
    warnings.simplefilter("ignore")
    with initialize_config_dir(config_dir=str(conf_dir), version_base="1.3"):
        def spec(experiment, controller):
            return run_spec(to_plain(compose("config", overrides=[f"experiment={experiment}",
                                                                  f"controller={controller}", "horizon=0.01"])))

        for family, items in family_items.items():
            fam = families.FAMILIES[family]
            t0 = time.perf_counter()
            for experiment, controller, _ in items:
                s = spec(experiment, controller)
                loop = fam.build(s)
                x0, _ = fam.initial_state(s)
                X = np.asarray(x0, dtype=float)[None, :]
                t = np.zeros(1)
                fam.observables(s, t, X, loop.control(t, X), np.zeros(1))
                loop.error(t, X)
                loop.drift(X)
                done.append(f"{experiment}-{controller}")
            per[family] = round(time.perf_counter() - t0, 1)
        first = next(iter(item for items in family_items.values() for item in items), None)
        if integrator and first is not None:
            from ..sim.batch import BatchSettings, simulate_batch

            t0 = time.perf_counter()
            s = spec(first[0], first[1])
            fam = families.FAMILIES[s.family]
            families.run(s, twin=False)
            simulate_batch(fam.build(s), fam.basin_initial_states(s, 1, 2, 1.0)[0], BatchSettings(horizon=0.01))
            done.append("integrator")
            per["integrator"] = round(time.perf_counter() - t0, 1)
    return {"done": done, "seconds": round(time.perf_counter() - started, 1), "per": per, "pid": os.getpid()}


def stamp_path(pipeline_yaml: Path) -> Path:
    """The stamp of a complete cache: in this source state's cache directory, named after the pipeline's loops."""
    digest = hashlib.sha1(json.dumps(pipeline_items(pipeline_yaml), sort_keys=True).encode()).hexdigest()[:12]
    return Path(os.environ["NUMBA_CACHE_DIR"]) / f".complete-{digest}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m pipeline.stages.kernels", description=__doc__.split("\n\n")[0])
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="processes (default: one per CPU)")
    parser.add_argument("--pipeline", type=Path, default=REPO / "conf" / "pipeline.yaml")
    parser.add_argument("--force", action="store_true", help="run even if the cache is stamped complete")
    args = parser.parse_args(argv)
    if args.jobs < 1:
        print(f"--jobs = {args.jobs}: expected a number ≥ 1", file=sys.stderr)
        return 2
    try:
        stamp = stamp_path(args.pipeline)
    except BadInput as err:
        return fail(err)
    if stamp.exists() and not args.force:
        print(f"kernels: the cache {stamp.parent.name} is complete for conf/pipeline.yaml")
        return 0
    fams = pipeline_items(args.pipeline)
    groups = deal(fams, max(1, min(args.jobs, len(fams))))
    work = [({f: fams[f] for f in g}, args.pipeline.parent, i == 0) for i, g in enumerate(groups)]
    started = time.perf_counter()
    print(f"kernels: compiling or loading the loops of {', '.join(sorted(fams))} in {len(work)} process(es) "
          f"(a cold cache: ≈ {max(group_seconds(fams, groups)):.0f} s of compiling, by COMPILE_SECONDS; a warm one: "
          f"a few seconds of loading)", flush=True)
    if len(work) == 1:
        results = [_warm(work[0])]
    else:
        import multiprocessing as mp

        with mp.get_context("spawn").Pool(len(work)) as pool:
            results = pool.map(_warm, work)
    for g, r in zip(groups, results):
        print(f"  {'+'.join(g) or '-'}: {len(r['done'])} item(s) in {r['seconds']} s")
    stamp.parent.mkdir(parents=True, exist_ok=True)
    stamp.write_text(json.dumps({"groups": groups, "seconds": [r["seconds"] for r in results]}) + "\n")
    print(f"kernels: ready in {time.perf_counter() - started:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Where a cold compile goes: every loop of conf/pipeline.yaml compiled one item after the other in one process (its
field, its observables, its error and drift, then the single-run integrator with the first loop, the batch
integrator with the first study's), each phase timed. The weights of ``pipeline.stages.kernels.COMPILE_SECONDS``
come from it. Run it in a cold cache (it writes only the numba cache):

    NUMBA_CACHE_DIR=$(mktemp -d) python tests/benchmarks/compile_profile.py
"""
import sys
import time
import warnings
from pathlib import Path

import numpy as np
from hydra import compose, initialize_config_dir

from pipeline import families
from pipeline.sim.batch import BatchSettings, simulate_batch
from pipeline.stages.config import run_spec, to_plain
from pipeline.stages.kernels import pipeline_items

CONF = Path(__file__).resolve().parents[2] / "conf"


def main() -> int:
    warnings.simplefilter("ignore")
    started = time.perf_counter()
    per_family: dict[str, float] = {}
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        for family, items in pipeline_items(CONF / "pipeline.yaml").items():
            fam = families.FAMILIES[family]
            for experiment, controller, batch in items:
                spec = run_spec(to_plain(compose("config", overrides=[
                    f"experiment={experiment}", f"controller={controller}", "horizon=0.01"])))
                t = [time.perf_counter()]
                loop = fam.build(spec)
                x0, _ = fam.initial_state(spec)
                X, T = np.asarray(x0, dtype=float)[None, :], np.zeros(1)
                loop.control(T, X)
                t.append(time.perf_counter())
                fam.observables(spec, T, X, loop.control(T, X), np.zeros(1))
                loop.error(T, X)
                loop.drift(X)
                t.append(time.perf_counter())
                families.run(spec, twin=False)
                t.append(time.perf_counter())
                if batch:
                    simulate_batch(fam.build(spec), fam.basin_initial_states(spec, 1, 2, 1.0)[0],
                                   BatchSettings(horizon=0.01))
                t.append(time.perf_counter())
                d = np.diff(t)
                per_family[family] = per_family.get(family, 0.0) + d[0] + d[1]
                per_family["integrator"] = per_family.get("integrator", 0.0) + d[2] + d[3]
                print(f"{family:10s} {experiment:22s} {controller:20s} loop {d[0]:5.1f} s  observables {d[1]:5.1f} s"
                      f"  single run {d[2]:5.1f} s  batch {d[3]:5.1f} s", flush=True)
    print("per family (s):", {k: round(float(v), 1) for k, v in per_family.items()})
    print(f"total {time.perf_counter() - started:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())

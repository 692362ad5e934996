"""Where a cold compile goes: what ``make kernels`` compiles (``pipeline.stages.kernels._warm``: every loop of
conf/pipeline.yaml with its observables, error and drift, then the single-run and batch integrators), in one process,
timed per family and for the integrator. ``pipeline.stages.kernels.COMPILE_SECONDS`` comes from it. Run it in a cold
cache (it writes only the numba cache):

    NUMBA_CACHE_DIR=$(mktemp -d) python tests/benchmarks/compile_profile.py
"""
import sys
from pathlib import Path

from pipeline.stages.kernels import _warm, pipeline_items

CONF = Path(__file__).resolve().parents[2] / "conf"


def main() -> int:
    result = _warm((pipeline_items(CONF / "pipeline.yaml"), CONF, True))
    for name, seconds in sorted(result["per"].items(), key=lambda kv: -kv[1]):
        print(f"{name:12s} {seconds:6.1f} s")
    print(f"total {result['seconds']:.1f} s ({len(result['done'])} items)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

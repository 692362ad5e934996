"""Where a cold compile goes: what ``make kernels`` compiles (``pipeline.stages.kernels._warm``: every loop of
conf/pipeline.yaml with its observables, error and drift, then the single-run and batch integrators), in one process,
timed per family and for the integrator. ``pipeline.stages.kernels.COMPILE_SECONDS`` comes from it. With
``--functions N``, also the N functions that cost the most, from numba's compile events: each function's compile time
without that of the functions it calls (their own entries), and its number of specialisations (one per distinct
argument types). Run it in a cold cache (it writes only the numba cache):

    NUMBA_CACHE_DIR=$(mktemp -d) python tests/benchmarks/compile_profile.py [--functions 20]
"""
import argparse
import collections
import sys
import time
from pathlib import Path

CONF = Path(__file__).resolve().parents[2] / "conf"


class _CompileTimes:
    """A numba event listener: per compiled function (``module.qualname``), the seconds spent compiling it minus the
    compiles nested inside (its callees), and its compile count (one per specialisation)."""

    def __init__(self):
        self.seconds: dict[str, float] = collections.defaultdict(float)
        self.count: collections.Counter = collections.Counter()
        self._stack: list = []

    def on_start(self, ev):
        self._stack.append([time.perf_counter(), 0.0])

    def on_end(self, ev):
        started, nested = self._stack.pop()
        spent = time.perf_counter() - started
        d = ev.data.get("dispatcher")
        name = f"{getattr(d, '__module__', '?')}.{getattr(d, '__qualname__', d)}"
        self.seconds[name] += spent - nested
        self.count[name] += 1
        if self._stack:
            self._stack[-1][1] += spent


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--functions", type=int, default=0, help="list the N functions that cost the most")
    args = ap.parse_args(argv)
    from numba.core import event

    times = _CompileTimes()
    listener = type("Listener", (event.Listener,), {"on_start": lambda s, ev: times.on_start(ev),
                                                    "on_end": lambda s, ev: times.on_end(ev)})()
    event.register("numba:compile", listener)
    from pipeline.stages.kernels import _warm, pipeline_items

    result = _warm((pipeline_items(CONF / "pipeline.yaml"), CONF, True))
    for name, seconds in sorted(result["per"].items(), key=lambda kv: -kv[1]):
        print(f"{name:12s} {seconds:6.1f} s")
    print(f"total {result['seconds']:.1f} s ({len(result['done'])} items)")
    if args.functions:
        print(f"\n{sum(times.count.values())} compiles, {sum(times.seconds.values()):.1f} s without nesting; "
              f"the {args.functions} that cost the most (s, specialisations):")
        for name, seconds in sorted(times.seconds.items(), key=lambda kv: -kv[1])[:args.functions]:
            print(f"{seconds:6.2f} {times.count[name]:3d}  {name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""numba's on-disk cache holds for the compiled core across processes (issue 20): a closed loop's C-callable functions
and the integrator that takes them are loaded from the cache — not compiled — in a fresh process, for single runs and
for basin batches (a ``prange`` kernel), and the integrator serves every loop with one compiled version (it is typed by
the loops' function signatures, not by the loop). The cache is this checkout's (``make test`` filled it in its
``kernels`` step; a first process fills it where it lacks them): compiling into a cold cache and loading from it in a
second process is tested on a small kernel, ``test_two_copies_of_the_sources_at_different_paths_share_one_cache``
(a cold compile of the whole core costs ≈ 40 s of CPU)."""
import json
import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

SCRIPT = r"""
import json, sys
import numpy as np
sys.path.insert(0, {repo!r})
from numba.core import event
compiled = []
class Listener(event.Listener):
    def on_start(self, ev):
        d = ev.data.get("dispatcher")
        compiled.append(f"{{getattr(d, '__module__', '?')}}.{{getattr(d, '__qualname__', d)}}")
    def on_end(self, ev):
        pass
event.register("numba:compile", Listener())
from pipeline.control import so3_loop
from pipeline.sim.batch import BatchSettings, simulate_batch
from pipeline.sim.core import integrate_batch, integrate_single
from pipeline.sim.loop import CompiledLoop
from pipeline.sim.single import simulate_grid
from pipeline.sim.status import N_STATS
p = so3_loop.params(1.0, [4.0, 4.5, 4.2], [-3.5, -3.5, -3.7], np.diag([4.0, 5.0, 6.3]), np.diag([1.0, 1.2, 2.0]))
x0 = np.concatenate([np.eye(3).ravel(), [1.0, 2.2, 5.1], np.eye(3).ravel(), [-0.8, -0.3, -0.5]])
grid = np.linspace(0.0, 0.5, 6)
field_hits = []
for name in sys.argv[1:]:
    loop = CompiledLoop(so3_loop.LOOPS[name], p, so3_loop.DIM)
    out = (np.empty((6, 24)), np.empty(6), np.empty(N_STATS))
    simulate_grid(loop, x0, grid, "DOP853", 1e-9, 1e-11, np.inf, 1e6, 0, *out)
    simulate_batch(loop, np.tile(x0, (4, 1)), BatchSettings(horizon=0.5))
    field_hits.append(loop.functions.field.cache_hits)
print(json.dumps({{"compiled": compiled,
                   "single_hits": sum(integrate_single.stats.cache_hits.values()),
                   "batch_hits": sum(integrate_batch.stats.cache_hits.values()),
                   "single_versions": len(integrate_single.overloads),
                   "batch_versions": len(integrate_batch.overloads),
                   "field_hits": field_hits}}))
"""


def _run(*loops):
    """The script in a fresh process on this checkout's cache (``pipeline._numba_cache_dir``, as a stage has it). Set
    in its environment: the script imports numba before the package, and numba reads ``NUMBA_CACHE_DIR`` once, at
    import (without it, it caches beside the sources, in ``__pycache__``)."""
    from pipeline import _numba_cache_dir

    env = {k: v for k, v in os.environ.items() if k != "AGAT_NUMBA_CACHE_AUTO"}
    env["NUMBA_CACHE_DIR"] = _numba_cache_dir(str(REPO / "pipeline"))
    out = subprocess.run([sys.executable, "-c", SCRIPT.format(repo=str(REPO)), *loops], env=env, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def test_a_fresh_process_loads_the_compiled_core_from_the_cache_and_one_integrator_serves_two_loops():
    loops = ("agat_lie", "bullo_murray")
    _run(*loops)  # what the cache lacks is compiled and written here (nothing, after make test's kernels step)
    second = _run(*loops)
    assert second["compiled"] == []  # nothing compiled: loop functions and integrator loaded from disk
    assert second["field_hits"] == [1, 1]  # each loop's field: its machine code from the cache
    assert second["single_hits"] == 1 and second["batch_hits"] == 1  # the integrators: loaded once …
    assert second["single_versions"] == 1 and second["batch_versions"] == 1  # … and one version serves both loops


COPY_SCRIPT = r"""
import json, sys
import numpy as np
sys.path.insert(0, sys.argv[1])
from numba.core import event
compiled = []
class Listener(event.Listener):
    def on_start(self, ev):
        compiled.append(str(ev.data.get("dispatcher")))
    def on_end(self, ev):
        pass
event.register("numba:compile", Listener())
import pipeline
from pipeline.geometry import sphere
assert pipeline.__file__.startswith(sys.argv[1]), pipeline.__file__
out = np.empty((3, 3))
sphere.tangent_projector_k(np.array([0.0, 0.6, 0.8]), out)
print(json.dumps({"compiled": compiled, "hits": sum(sphere.tangent_projector_k.stats.cache_hits.values())}))
"""


def test_two_copies_of_the_sources_at_different_paths_share_one_cache(tmp_path):
    """numba files a kernel by its folder's place in the package (``pipeline.kernels._cache_by_package_path``), not by
    the folder's absolute path: a copy of the package elsewhere (the end-to-end test's copy of the checkout) loads
    what this one compiled into the same cache directory, without compiling."""
    import shutil

    for name in ("a", "b"):
        shutil.copytree(REPO / "pipeline", tmp_path / name / "pipeline", ignore=shutil.ignore_patterns("__pycache__"))
    env = {k: v for k, v in os.environ.items() if k != "AGAT_NUMBA_CACHE_AUTO"}
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "cache")

    def run(name):
        out = subprocess.run([sys.executable, "-c", COPY_SCRIPT, str(tmp_path / name)], env=env, check=True,
                             capture_output=True, text=True, cwd=tmp_path).stdout
        return json.loads(out.strip().splitlines()[-1])

    first, second = run("a"), run("b")
    assert any("tangent_projector_k" in c for c in first["compiled"]) and first["hits"] == 0  # a cold cache
    assert second["compiled"] == [] and second["hits"] == 1  # the other copy's machine code, loaded
    assert sorted(p.name for p in (tmp_path / "cache").iterdir()) == ["pipeline", "pipeline.geometry"]


NUMBA_FIRST = r"""
import json, sys
import numba  # before the package: numba reads NUMBA_CACHE_DIR (unset here) at its import
import numpy as np
sys.path.insert(0, sys.argv[1])
from pipeline.geometry import sphere
out = np.empty((3, 3))
sphere.tangent_projector_k(np.array([0.0, 0.6, 0.8]), out)
print(json.dumps({"cache_dir": numba.core.config.CACHE_DIR}))
"""


def test_a_script_that_imports_numba_first_still_caches_in_the_checkouts_cache(tmp_path):
    """``pipeline`` sets NUMBA_CACHE_DIR to its own cache directory and has numba reread it: without that, a script
    that imports numba before the package would file the kernels beside the sources (``__pycache__``)."""
    import shutil

    shutil.copytree(REPO / "pipeline", tmp_path / "pipeline", ignore=shutil.ignore_patterns("__pycache__"))
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "AGAT_NUMBA_CACHE_AUTO")}
    out = subprocess.run([sys.executable, "-c", NUMBA_FIRST, str(tmp_path)], env=env, check=True, capture_output=True,
                         text=True, cwd=tmp_path).stdout
    cache = Path(json.loads(out.strip().splitlines()[-1])["cache_dir"])
    assert cache.parent == tmp_path / ".numba_cache"
    assert list((cache / "pipeline.geometry").glob("sphere.tangent_projector_k-*.nbi"))
    assert not [p for p in (tmp_path / "pipeline").rglob("__pycache__/*") if p.suffix in (".nbi", ".nbc", ".lock")]

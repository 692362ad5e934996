"""agat: reproducible experiments for 'On Almost-Global Tracking for a Certain Class of Simple Mechanical Systems'.

Layers, imports downward only (tests/test_imports.py checks it):
  stages/    the DVC stages and the CLI boundary (Hydra configs → typed specs; the only modules that touch files)
  plots/     figure style, per-family figure makers, basin figures, table formatters
  analysis/  run metrics and basin summaries
  families/  one module per experiment family: geometry + law + dynamics wired into a closed loop; observables
  sim/       the single-run and batch integrators, samplers
  control/   navigation functions, error maps and their tensors, the tracking laws
  geometry/  manifolds and groups (S², h⁻¹(0), L, SO(3), the rigid body)
  spec       typed specs and validators (a leaf)
"""

import os as _os

KERNEL_FOLDERS = ("geometry", "control", "sim")
"""The folders that hold numba kernels (``cache=True``); their sources and ``KERNEL_FILES`` name the cache directory."""
KERNEL_FILES = ("kernels.py",)
"""Kernel modules at the package's top level (the compile-time objects every kernel layer uses)."""


def _numba_cache_dir(pkg: str | None = None) -> str:
    """<repo>/.numba_cache/<12 hex digits of a hash of the kernel sources: pipeline/kernels.py and
    pipeline/{geometry,control,sim}/*.py> — of this package, or of the package folder ``pkg`` (another copy).

    numba's on-disk cache (``cache=True``) of a function is keyed on *its own* file only, but the functions it calls
    are compiled into it: a change in a callee's file (a closed loop's kernel inside ``sim.core.integrate``) would
    leave the caller's cached machine code stale. A cache directory per state of the kernel sources makes every change
    there start from a fresh cache (one compile), while unchanged sources load from disk; edits to the stages,
    families, plots or analysis (no kernels there) keep the cache. Old directories can be deleted at any time.
    """
    import hashlib

    pkg = _os.path.abspath(pkg or _os.path.dirname(_os.path.abspath(__file__)))
    digest = hashlib.sha1()
    for name in KERNEL_FILES:
        digest.update(name.encode())
        with open(_os.path.join(pkg, name), "rb") as fh:
            digest.update(fh.read())
    for root, dirs, files in _os.walk(pkg):
        dirs[:] = sorted(d for d in dirs if d in KERNEL_FOLDERS) if root == pkg else sorted(
            d for d in dirs if d != "__pycache__")
        if root == pkg:
            continue
        for name in sorted(files):
            if name.endswith(".py"):
                path = _os.path.join(root, name)
                digest.update(_os.path.relpath(path, pkg).encode())
                with open(path, "rb") as fh:
                    digest.update(fh.read())
    return _os.path.join(_os.path.dirname(pkg), ".numba_cache", digest.hexdigest()[:12])


# Before numba is imported anywhere in the package. An explicit NUMBA_CACHE_DIR in the environment wins; one that an
# agat parent process set (marked in AGAT_NUMBA_CACHE_AUTO, inherited by subprocesses, possibly of another checkout)
# is recomputed for this process's sources.
if _os.environ.get("NUMBA_CACHE_DIR") in (None, _os.environ.get("AGAT_NUMBA_CACHE_AUTO")):
    _os.environ["NUMBA_CACHE_DIR"] = _os.environ["AGAT_NUMBA_CACHE_AUTO"] = _numba_cache_dir()
    if "numba" in __import__("sys").modules:
        # numba, imported before this package (a script's `import numba` first), read NUMBA_CACHE_DIR at its import
        # and would file every kernel decorated before its first compile beside the sources (__pycache__), the rest
        # here; it rereads the environment on request
        from numba.core import config as _numba_config

        _numba_config.reload_config()

"""Provenance recorded in every result file: git commit and dirtiness, package versions, platform."""
from __future__ import annotations

import platform
import subprocess
import sys
from importlib import metadata

PACKAGES = ("numpy", "scipy", "pandas", "pyarrow", "matplotlib", "hydra-core", "omegaconf", "dvc", "pipeline")


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(["git", *args], capture_output=True, text=True, timeout=10, check=True)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip()


def git_state() -> dict:
    """{commit, dirty}: HEAD and whether tracked files differ from it (untracked and ignored files don't count)."""
    commit = _git("rev-parse", "HEAD")
    status = _git("status", "--porcelain", "--untracked-files=no")
    return {"commit": commit, "dirty": None if status is None else bool(status)}


def package_versions() -> dict:
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def provenance() -> dict:
    return {
        "git": git_state(),
        "packages": package_versions(),
        "python": sys.version.split()[0],
        "platform": platform.platform(),
    }

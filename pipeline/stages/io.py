"""File writing for the stage scripts: every file is written to a temporary name in the same folder and renamed
into place (``os.replace`` is atomic on POSIX), so an interrupted run never leaves a half-written output."""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any, Callable


def atomic_write(path: Path | str, write: Callable[[Path], None]) -> Path:
    """Call ``write(tmp_path)`` then rename tmp → path. The temporary file is removed if ``write`` fails."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        write(tmp_path)
        os.chmod(tmp_path, 0o644)
        os.replace(tmp_path, path)
    except BaseException:
        tmp_path.unlink(missing_ok=True)
        raise
    return path


def write_text(path: Path | str, text: str) -> Path:
    return atomic_write(path, lambda p: p.write_text(text, encoding="utf-8"))


def dumps_json(obj: Any) -> str:
    """Deterministic JSON: sorted keys, 2-space indent, NaN/inf as null."""
    return json.dumps(_clean(obj), indent=2, sort_keys=True, ensure_ascii=False) + "\n"


def write_json(path: Path | str, obj: Any) -> Path:
    return write_text(path, dumps_json(obj))


def read_json(path: Path | str) -> Any:
    return json.loads(Path(path).read_text(encoding="utf-8"))


def write_parquet(path: Path | str, frame) -> Path:
    return atomic_write(path, lambda p: frame.to_parquet(p, index=False))


def _clean(obj: Any) -> Any:
    import math

    import numpy as np

    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _clean(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        x = float(obj)
        return x if math.isfinite(x) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def save_figure(fig, stem: Path | str) -> list[Path]:
    """Write ``stem.pdf`` and ``stem.png`` (atomic, reproducible bytes: ``plots.style`` metadata) and close the figure."""
    import matplotlib.pyplot as plt

    from ..plots.style import PDF_METADATA, PNG_METADATA, STYLE

    stem = Path(stem)
    out = []
    with plt.rc_context(STYLE):
        for ext, meta in (("pdf", PDF_METADATA), ("png", PNG_METADATA)):
            path = stem.with_suffix(f".{ext}")
            atomic_write(path, lambda p, e=ext, m=meta: fig.savefig(p, format=e, metadata=m))
            out.append(path)
    plt.close(fig)
    return out

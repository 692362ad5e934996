"""File writing for the stage scripts.

* Every file is written to a temporary name in the same folder and renamed into place (``os.replace`` is atomic on
  POSIX), so an interrupted run never leaves a half-written output.
* Temporary files and folders carry this project's own name, ``.agat-tmp-<target name>@<8 random chars>[.tmp]``
  (``TMP_PREFIX``), and clean-up (``remove_stale``) removes nothing else: an unrelated ``.x.tmp`` is never touched.
* A run folder is written aside (``staged_dir``: a temporary sibling folder, same filesystem) and swapped into place
  only when it is complete, so an existing run is replaced only by a run that succeeded.
* One writer per output folder: ``output_lock`` takes an ``fcntl.flock`` on a lock file beside the output
  (``<folder>/.agat-locks/``, one namespace for every stage); a second writer gets ``Locked`` (the stages turn it into
  one line and exit status 2).
"""
from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import errno
import fcntl
import hashlib
import json
import multiprocessing
import os
import re
import shutil
import tempfile
from pathlib import Path
from typing import Any, Callable, Iterator

TMP_PREFIX = ".agat-tmp-"
TMP_SEP = "@"  # never part of a run id or an output name (pipeline.spec.NAME_CHARS), so a prefix match is exact
LOCK_DIR = ".agat-locks"


def tmp_prefix(name: str) -> str:
    return f"{TMP_PREFIX}{name}{TMP_SEP}"


def is_tmp_of(candidate: str, name: str) -> bool:
    """Whether ``candidate`` is one of this project's temporary names for the output ``name``."""
    return re.fullmatch(re.escape(tmp_prefix(name)) + r"[a-z0-9_]{8}(\.tmp)?", candidate) is not None


def remove_stale(folder: Path | str, names: list[str] | None = None) -> list[Path]:
    """Remove this project's temporary files and folders in ``folder`` (only those of ``names`` if given; the caller
    holds the output lock, so no live writer owns them). Anything not named ``.agat-tmp-…@xxxxxxxx[.tmp]`` is kept."""
    folder = Path(folder)
    if not folder.is_dir():
        return []
    removed = []
    for p in folder.iterdir():
        if not p.name.startswith(TMP_PREFIX):
            continue
        if names is None:
            ok = re.fullmatch(re.escape(TMP_PREFIX) + r"[^@/]+@[a-z0-9_]{8}(\.tmp)?", p.name) is not None
        else:
            ok = any(is_tmp_of(p.name, n) for n in names)
        if not ok:
            continue
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p, ignore_errors=True)
        else:
            p.unlink(missing_ok=True)
        removed.append(p)
    return removed


def atomic_write(path: Path | str, write: Callable[[Path], None]) -> Path:
    """Call ``write(tmp_path)`` then rename tmp → path. The temporary file is removed if ``write`` fails."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=tmp_prefix(path.name), suffix=".tmp", dir=path.parent)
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


# ----------------------------------------------------------------------------------- write aside, swap in --
_RENAME_EXCHANGE = 2


def _exchange(a: Path, b: Path) -> bool:
    """Atomically exchange two paths (Linux renameat2 RENAME_EXCHANGE); False where unsupported."""
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    AT_FDCWD = -100
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    if fn(AT_FDCWD, os.fsencode(a), AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    if ctypes.get_errno() in (errno.ENOSYS, errno.EINVAL, errno.EOPNOTSUPP, errno.EXDEV):
        return False
    raise OSError(ctypes.get_errno(), os.strerror(ctypes.get_errno()), str(a))


def swap_into_place(staged: Path, target: Path) -> None:
    """Make the finished folder ``staged`` the folder ``target``; the previous ``target`` (if any) is removed."""
    if target.exists() and not target.is_symlink() and target.is_dir():
        if not _exchange(staged, target):
            old = Path(tempfile.mkdtemp(prefix=tmp_prefix(target.name), dir=target.parent))
            os.rmdir(old)
            os.rename(target, old)
            os.rename(staged, target)
            staged = old
        else:
            pass  # staged now holds the previous run
        shutil.rmtree(staged, ignore_errors=True)
        return
    if target.is_symlink() or target.exists():
        target.unlink()
    os.rename(staged, target)


@contextlib.contextmanager
def staged_dir(target: Path | str) -> Iterator[Path]:
    """Yield a fresh temporary folder next to ``target``; on success it replaces ``target`` (atomically where the OS
    can exchange two folders), on any failure it is removed and ``target`` is left as it was."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    staged = Path(tempfile.mkdtemp(prefix=tmp_prefix(target.name), dir=target.parent))
    try:
        yield staged
        os.chmod(staged, 0o755)
        swap_into_place(staged, target)
    except BaseException:
        shutil.rmtree(staged, ignore_errors=True)
        raise


COMMIT_JOURNAL = TMP_PREFIX + "commit.json"
"""In a folder while a commit of several files into it is under way (``commit_files``): which staged folder holds the
new set and which files. A reader refuses a folder that has one (``results.check_committed``); the next writer, under
the folder's lock, finishes the commit first (``recover_commit``)."""


def commit_files(staged: Path, target: Path, order: list[str]) -> None:
    """Move the files ``order`` from ``staged`` into ``target``, all or nothing: first the journal (``COMMIT_JOURNAL``,
    written atomically: the new set is complete in ``staged``), then the renames in ``order`` — the last one (the
    marker of a finished result, summary.json) last —, then the journal is removed. Until a rename, the old file is
    in place; a commit interrupted in between (a crash, a failing rename) leaves the journal and ``staged``, so readers
    refuse the mixed folder and the next writer rolls the commit forward (``recover_commit``). The caller removes
    ``staged`` after a commit that returned."""
    target.mkdir(parents=True, exist_ok=True)
    write_json(target / COMMIT_JOURNAL, {"staged": staged.name, "files": list(order)})
    for name in order:
        os.replace(staged / name, target / name)
    (target / COMMIT_JOURNAL).unlink()


class BadJournal(ValueError):
    """A commit journal that does not name this project's staged sibling and plain file names."""


def recover_commit(target: Path | str) -> bool:
    """Finish a commit into ``target`` that was interrupted (its journal is there; the caller holds ``target``'s lock):
    every file still in the staged folder is moved into place in the journal's order, then the journal and the staged
    folder are removed. True if there was one to finish. A journal naming anything but this project's temporary
    sibling of ``target`` and plain file names is refused (``BadJournal``), never followed."""
    target = Path(target)
    journal = target / COMMIT_JOURNAL
    if not journal.is_file():
        return False
    rec = read_json(journal)
    staged_name, files = (rec.get("staged"), rec.get("files")) if isinstance(rec, dict) else (None, None)
    if not (isinstance(staged_name, str) and is_tmp_of(staged_name, target.name) and isinstance(files, list)
            and all(isinstance(f, str) and f and "/" not in f and f not in (".", "..") for f in files)):
        raise BadJournal(f"{journal}: not a commit journal of this project (remove it after checking the folder)")
    staged = target.parent / staged_name
    for name in files:
        if (staged / name).exists():
            os.replace(staged / name, target / name)
    journal.unlink()
    shutil.rmtree(staged, ignore_errors=True)
    return True


# ------------------------------------------------------------------------------------------------- locking --
class Locked(RuntimeError):
    """Another process holds the lock of an output folder."""


def lock_path(out: Path | str) -> Path:
    """The lock file of the output ``out``: ``<its folder>/.agat-locks/<name>-<12 hex digits of its real path>.lock``.
    One namespace for every stage: the lock of a folder or file follows from the output itself (its resolved real
    path), not from the results folder a stage was given, so the sweep stage and sweep_merge writing one study, or two
    spellings of one folder (a symlink), take the same lock (issue 23)."""
    out = Path(out).resolve()
    digest = hashlib.sha256(str(out).encode()).hexdigest()[:12]
    return out.parent / LOCK_DIR / f"{out.name or 'root'}-{digest}.lock"


def lock_held(out: Path | str) -> bool:
    """Whether some open file holds the lock of ``out`` (this process's own ``output_lock`` included: a flock is per
    open file). A worker of a multirun checks it before it moves its result into place: a worker whose parent (the
    lock holder) was killed never writes without the lock."""
    path = lock_path(out)
    if not path.is_file():
        return False
    with open(path, "a+") as f:
        try:
            fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return True
        fcntl.flock(f.fileno(), fcntl.LOCK_UN)
        return False


HOLDER = "AGAT_LOCK_HOLDER"
"""Environment variable ``<host>:<pid>`` of the process that holds the output locks of a command (``cli.run_hydra``,
``simulate_runs``), inherited by the workers a launcher starts (joblib/loky, submitit)."""


class LockLost(RuntimeError):
    """A worker's lock holder is gone (killed): the worker may not write."""


def _host() -> str:
    import socket

    return socket.gethostname()


@contextlib.contextmanager
def holding(*outs: Path | str) -> Iterator[None]:
    """``output_lock(*outs)`` and, for the duration, ``HOLDER`` naming this process (for its workers)."""
    with output_lock(*outs):
        saved = os.environ.get(HOLDER)
        os.environ[HOLDER] = f"{_host()}:{os.getpid()}"
        try:
            yield
        finally:
            if saved is None:
                os.environ.pop(HOLDER, None)
            else:
                os.environ[HOLDER] = saved


def worker_setup() -> None:
    """In a worker process of a lock holder on this host (``HOLDER`` names another process here): the worker dies with
    its parent (Linux ``prctl(PR_SET_PDEATHSIG, SIGTERM)``), so a SIGKILL of the command does not leave workers that
    compute on without the lock. Elsewhere (a SLURM node, a process of its own) nothing."""
    holder = os.environ.get(HOLDER, "")
    host, _, pid = holder.rpartition(":")
    if not pid.isdigit() or host != _host() or int(pid) == os.getpid():
        return
    try:
        import signal

        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        libc.prctl(1, signal.SIGTERM, 0, 0, 0)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass
    if os.getppid() == 1 or not _alive(int(pid)):  # the parent died before prctl took effect
        raise LockLost(f"the process {pid} that holds this job's output lock is gone: the job does not run")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def require_lock(out: Path | str) -> None:
    """Before a job moves its result into place: where ``HOLDER`` names a process of this host, that process is alive
    and the lock of ``out`` is held; else ``LockLost`` (nothing is moved). A job of its own (no holder) or on another
    host (SLURM) is not checked here: its command holds the lock on the submitting host."""
    holder = os.environ.get(HOLDER, "")
    host, _, pid = holder.rpartition(":")
    if not pid.isdigit() or host != _host():
        return
    if not _alive(int(pid)) or not lock_held(out):
        raise LockLost(f"{out}: the process {pid} that held its output lock is gone; this job's result is not written "
                       "(run the command again)")


@contextlib.contextmanager
def output_lock(*outs: Path | str) -> Iterator[None]:
    """Hold an exclusive, non-blocking ``flock`` per output (folder or file) for the duration; ``Locked`` if another
    process writes one of them. The lock files live beside the outputs (``lock_path``: ``.agat-locks/``, in
    .dvcignore and .gitignore, part of no DVC output)."""
    with contextlib.ExitStack() as stack:
        for out in outs:
            path = lock_path(out)
            path.parent.mkdir(parents=True, exist_ok=True)
            f = stack.enter_context(open(path, "a+"))
            try:
                fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise Locked(f"{out}: another process is writing it right now (lock {path}); wait for it to finish "
                             f"and run again") from None
            stack.callback(fcntl.flock, f.fileno(), fcntl.LOCK_UN)
        yield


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


_PENDING: list = []
"""The figures ``save_figures`` hands to its forked workers (inherited at fork, addressed by index)."""


def _save_pending(job: tuple[int, str]) -> list[str]:
    i, out = job
    stem, fig = _PENDING[i]
    return [str(p) for p in save_figure(fig, Path(out) / stem)]


def cpus() -> int:
    """The CPUs this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def workers() -> int:
    """The processes a stage shares its independent jobs among (``forked_map``): ``$AGAT_WORKERS`` if set, else
    ``cpus()``. Raises ``ConfigError`` naming the variable if it is not a positive whole number."""
    env = os.environ.get("AGAT_WORKERS", "")
    if not env:
        return cpus()
    if not env.isdigit() or int(env) < 1:
        from ..spec import ConfigError

        raise ConfigError("AGAT_WORKERS", env, "expected a number of processes",
                          "a whole number ≥ 1; 1 runs every job in the stage's own process")
    return int(env)


def forked_map(job: Callable[[Any], Any], items, workers: int) -> Iterator:
    """``job(item)`` for every item, yielded in the items' order; with ``workers`` > 1 and two items or more, computed
    by that many forked processes (one item at a time each, the next to whichever is free). A worker inherits the
    parent's state at fork, so ``job`` — a module-level function — takes a small item (an index) and reads its
    inputs from a module global the caller set before iterating. The workers ignore SIGINT (``ignore_sigint``):
    Ctrl-C raises KeyboardInterrupt in the parent only, and leaving the ``Pool`` block terminates the workers at once
    (a ProcessPoolExecutor would wait for their jobs). The results, and so the caller's outputs, do not depend on
    ``workers``."""
    items = list(items)
    if workers <= 1 or len(items) < 2 or "fork" not in multiprocessing.get_all_start_methods():
        yield from map(job, items)
        return
    from . import ignore_sigint

    with multiprocessing.get_context("fork").Pool(min(workers, len(items)), initializer=ignore_sigint) as pool:
        yield from pool.imap(job, items, chunksize=1)


def save_figures(figs: list, out: Path, workers: int | None = None) -> list[Path]:
    """``save_figure`` for every (stem, Figure) of ``figs`` into ``out``; returns the files written. The figures are
    drawn already (a stage draws and checks everything before it writes); rendering them to PDF and PNG is most of a
    figure stage's time, so with ``workers`` > 1 (default ``cpus()``) forked processes render disjoint shares of them
    (``forked_map``) — each inherits the drawn figures at fork, and every file is still written atomically, so an
    error or interrupt in any worker leaves no half-written file. Same bytes as one process (``save_figure`` pins
    the metadata). A stem may be a path (``sweep_figures`` writes several folders with one pool)."""
    import matplotlib.pyplot as plt

    global _PENDING
    out = Path(out)
    _PENDING = list(figs)
    try:
        written = list(forked_map(_save_pending, [(i, str(out)) for i in range(len(figs))],
                                  cpus() if workers is None else workers))
    finally:
        _PENDING = []
        for _, fig in figs:
            plt.close(fig)
    return [Path(p) for files in written for p in files]

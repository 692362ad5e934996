"""Command-line boundary shared by the Hydra stages: bad input becomes one line on stderr and exit status 2.

Hydra itself reports composition errors (unknown keys, wrong types) with a message and exit status 1; ``run_hydra``
checks config-group choices first (so an unknown experiment/controller/solver name gets a one-line answer listing
the valid ones) and turns any failure *before* the task starts into exit status 2.
"""
from __future__ import annotations

import sys
from pathlib import Path
from typing import Callable, TypeVar

T = TypeVar("T")

CONF_DIR = Path(__file__).resolve().parents[2] / "conf"
GROUPS = ("experiment", "controller", "solver", "inertia", "sweep")


def group_choice_errors(argv: list[str], conf_dir: Path = CONF_DIR) -> list[str]:
    """Messages for ``group=name`` overrides naming a config that does not exist (multirun lists are split)."""
    errors = []
    for arg in argv:
        if "=" not in arg or arg.startswith(("-", "+", "~", "hydra")):
            continue
        key, value = arg.split("=", 1)
        if key not in GROUPS or not (conf_dir / key).is_dir():
            continue
        options = sorted(p.stem for p in (conf_dir / key).glob("*.yaml"))
        for name in value.split(","):
            if name and name not in options:
                errors.append(f"{key} = {name!r}: no such config (choose one of: {', '.join(options)}; "
                              f"they live in conf/{key}/)")
    return errors


NO_TASK_FLAGS = ("-m", "--multirun", "--cfg", "-c", "--info", "-i", "--help", "-h", "--hydra-help",
                 "--shell-completion", "-sc", "-p", "--package", "-cp", "-cn", "-cd", "--experimental-rerun")
"""Hydra flags after which the arguments are not all overrides, or no single job runs: validation is left to the job."""


class TaskStarted:
    flag = False


def _fail(messages: list[str]) -> None:
    for m in messages:
        print(f"error: {m}", file=sys.stderr)
    sys.exit(2)


def prevalidate(argv: list[str], validate: Callable[[dict], None] | None, config_name: str = "config") -> None:
    """Compose the config as Hydra will and run ``validate`` on it *before* Hydra creates any output folder, so that
    bad input writes nothing. Skipped for multiruns (each job validates itself)."""
    if validate is None or any(a in NO_TASK_FLAGS or a.startswith(("--config", "-c")) for a in argv):
        return
    from hydra import compose, initialize_config_dir

    from ..spec import ConfigError
    from .config import to_plain

    overrides = [a for a in argv if not a.startswith("-") and not a.startswith("hydra")]
    try:
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            cfg = compose(config_name=config_name, overrides=overrides)
    except Exception as exc:  # Hydra/OmegaConf composition errors: keep their message, drop the traceback
        parts = [str(exc)] + ([str(exc.__cause__)] if exc.__cause__ is not None else [])
        text = " — ".join(" ".join(p.split()) for p in parts)
        text = text.split(" reference_type=")[0].replace(" full_key:", "; key:")
        _fail([text])
    try:
        validate(to_plain(cfg))
    except ConfigError as err:
        _fail([str(err)])


def stage_task(cfg, run: Callable[[dict, Path], T]) -> T:
    """Body of a ``@hydra.main`` task: resolve the config, call ``run(plain_config, output_dir)``; a ``ConfigError``
    becomes one line on stderr and exit status 2."""
    from hydra.core.hydra_config import HydraConfig

    from ..spec import ConfigError
    from .config import to_plain

    TaskStarted.flag = True
    plain = to_plain(cfg)
    try:
        return run(plain, Path(HydraConfig.get().runtime.output_dir))
    except ConfigError as err:
        _fail([str(err)])


def run_hydra(main: Callable[[], None], argv: list[str] | None = None,
              validate: Callable[[dict], None] | None = None, config_name: str = "config") -> None:
    """Run a ``@hydra.main`` function; exit 2 on bad group names or composition errors, with Hydra's message."""
    argv = sys.argv[1:] if argv is None else argv
    errors = group_choice_errors(argv)
    if errors:
        _fail(errors)
    prevalidate(argv, validate, config_name)
    try:
        main()
    except SystemExit as exc:
        if exc.code not in (0, None) and not TaskStarted.flag:
            sys.exit(2)
        raise

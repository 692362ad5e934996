"""Stage ``tune`` (issue 26): each law at its own best gains — Pareto fronts of tracking error against effort, searched
by Hydra's Optuna sweeper (NSGA-II, a fixed seed).

    python -m pipeline.stages.tune                         # every conf/tune/*.yaml → results/tune/
    python -m pipeline.stages.tune so3                     # one search space (its experiments × laws)
    python -m pipeline.stages.tune so3 hydra.sweeper.n_trials=200 hydra.sweeper.sampler.seed=7   # Hydra overrides
    python -m pipeline.stages.tune --compare results/tune results/seed7/tune   # two outputs' fronts: ε-indicators

A study is one experiment × one law: a Hydra multirun of the task ``trial`` (conf/tuning.yaml with
``tune=<family> experiment=<e> controller=<law>``) whose sweeper is the Optuna plugin. The sweeper sets the gains
``tune.gains.*`` (search ranges in conf/tune/<family>.yaml), each trial composes its ``RunSpec`` through
``config.run_spec`` and simulates it through the library (``families.run``) inside the sweeping process (Hydra's basic
launcher), and returns the two objectives of ``analysis.tuning.score`` (∫e dt, ∫|u|² dt), or the penalty for an
infeasible run (a breakdown, or peak |u| above ``tune.u_cap``). The trials are kept in memory, not written per trial.

Writes ``<results_dir>/tune/`` (written aside, swapped in when every study has finished), per experiment
``<experiment>/``: ``trials_<law>.csv`` (every trial: gains, objectives, status, feasible, on the front),
``pareto.csv`` (the Pareto set of every law), ``summary.json`` (per law: trials, feasible trials, front, hypervolume
with its reference point, the paper's gains as a point; the verdicts of ``analysis.tuning.compare_fronts`` between the
proposed law and each Bullo–Murray law; the resolved configs with the sweeper's settings; provenance without
timings) and ``fronts.png``/``fronts.pdf`` (every law's front, the paper's gains marked). Deterministic: fixed seeds,
trials one after the other within a study, no timings in any output. The studies are independent: they are shared
out to ``$AGAT_WORKERS`` forked processes (default: one per CPU), and the bytes do not depend on how many.
"""
from __future__ import annotations

import contextlib
import re
import shutil
import sys
import tempfile
from pathlib import Path

import hydra
from omegaconf import DictConfig

from ..spec import ConfigError
from . import io
from .cli import CONF_DIR, MAIN_CONFIG_PATH
from .config import run_spec, to_plain

TRIALS: list[dict] = []
"""The trials of the study being swept, appended by ``trial`` (which runs inside this process); ``sweep_study`` empties
it before a study and hands its contents back after."""

GAIN_KEY = re.compile(r"^(?P<name>[a-z][a-z_]*?)(?:_(?P<index>[1-9]))?$")


def apply_gains(controller: dict, gains: dict) -> dict:
    """The controller node with the sampled ``gains`` set: ``<name>`` → ``controller[name]``, ``<name>_<i>`` → the
    i-th entry (1-based) of the list ``controller[name]`` (a number there becomes a list of 3 first); null keeps the
    experiment's value."""
    out = {k: (list(v) if isinstance(v, list) else v) for k, v in controller.items()}
    for key, value in gains.items():
        if value is None:
            continue
        m = GAIN_KEY.match(key)
        if m is None or m.group("name") not in out:
            raise ConfigError(f"tune.gains.{key}", value, "names no controller gain",
                              "use <gain> or <gain>_<i> with a gain of conf/controller (kp, f_diss, p)")
        name, index = m.group("name"), m.group("index")
        if index is None:
            out[name] = float(value)
            continue
        current = out[name]
        entries = list(current) if isinstance(current, list) else [current] * 3
        if int(index) > len(entries):
            raise ConfigError(f"tune.gains.{key}", value, f"controller.{name} has {len(entries)} entries")
        entries[int(index) - 1] = float(value)
        out[name] = entries
    return out


def trial_run_config(plain: dict) -> tuple[dict, dict]:
    """A composed tuning config → (the run config with the trial's gains, the ``tune`` node). The run's control cap
    ``controller.u_max`` is ``tune.u_cap``: a run whose |u| reaches the cap ends there as a breakdown (the solver's
    cap event), so a trial above the cap costs no more than its run up to the cap (Theorem 1's law on S² otherwise
    crawls towards its singularity until |u| = 10⁶, seconds per trial)."""
    plain = dict(plain)
    tune = plain.pop("tune")
    plain["controller"] = {**apply_gains(plain["controller"], tune.get("gains") or {}), "u_max": float(tune["u_cap"])}
    return plain, tune


def evaluate(plain: dict):
    """Simulate the trial of a composed tuning config through the library; its ``analysis.tuning.Score`` and the run
    config it simulated."""
    from .. import families
    from ..analysis.tuning import score

    run_plain, tune = trial_run_config(plain)
    spec = run_spec(run_plain)
    sim = families.run(spec, twin=False)
    res = sim.result
    return score(sim.columns["t"], sim.columns["error"], res.u_l2sq, res.u_peak, res.status, res.t_end, spec.horizon,
                 float(tune["u_cap"]), res.reason), run_plain


@hydra.main(config_path=MAIN_CONFIG_PATH, config_name="tuning", version_base="1.3")
def trial(cfg: DictConfig) -> tuple[float, float]:
    """Hydra's task function of a tuning study: one trial's two objectives (the penalty pair if infeasible)."""
    from hydra.core.hydra_config import HydraConfig

    plain = to_plain(cfg)
    result, run_plain = evaluate(plain)
    gains = {k: v for k, v in (plain["tune"].get("gains") or {}).items()}
    TRIALS.append({"trial": int(HydraConfig.get().job.num), **gains, **result.record()})
    return result.objectives(plain["tune"]["penalty"])


# ------------------------------------------------------------------------------------------------- studies --
@contextlib.contextmanager
def _argv(argv: list[str]):
    saved = sys.argv
    sys.argv = argv
    try:
        yield
    finally:
        sys.argv = saved


def _clear_hydra() -> None:
    from hydra.core.global_hydra import GlobalHydra

    GlobalHydra.instance().clear()


def compose_study(overrides: list[str], sweep: bool = True) -> dict:
    """The composed tuning config for ``overrides`` (plain), with its ``hydra.sweeper`` node when ``sweep``."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    _clear_hydra()
    try:
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            cfg = compose("tuning", overrides=overrides, return_hydra_config=sweep)
            plain = to_plain(cfg) if not sweep else OmegaConf.to_container(cfg, resolve=False)
    except hydra.errors.HydraException as err:
        raise ConfigError("tune", " ".join(overrides), str(err).splitlines()[0]) from None
    finally:
        _clear_hydra()
    return plain


def sweeper_settings(overrides: list[str]) -> dict:
    """The sweeper's settings as they are composed (sampler, seed, trials, search space): recorded in summary.json."""
    node = compose_study(overrides)["hydra"]["sweeper"]
    return {k: node.get(k) for k in ("sampler", "direction", "n_trials", "n_jobs", "params")}


def sweep_study(overrides: list[str], sweep_dir: Path) -> tuple[list[dict], dict]:
    """One study as a Hydra multirun on the Optuna sweeper (in this process); its trials (in trial order) and the
    sweeper's own Pareto set (``optimization_results.yaml``)."""
    from omegaconf import OmegaConf

    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)  # its "study created" line, in colour, once per study
    TRIALS.clear()
    _clear_hydra()
    try:
        with _argv([sys.argv[0], "-m", *overrides, f"hydra.sweep.dir={sweep_dir}"]):
            trial()
    finally:
        _clear_hydra()
    trials = sorted(TRIALS, key=lambda r: r["trial"])
    TRIALS.clear()
    optuna_front = OmegaConf.to_container(OmegaConf.load(sweep_dir / "optimization_results.yaml"))
    return trials, optuna_front


# ------------------------------------------------------------------------------------------------- outputs --
def study_records(trials: list[dict], penalty: float) -> tuple[list[dict], "np.ndarray"]:
    """The trials with their ``on_front`` flag, and the feasible points (iae, u_l2sq) ``(n, 2)``."""
    import numpy as np

    from ..analysis.tuning import pareto_mask

    feasible = [r for r in trials if r["feasible"]]
    points = np.array([(r["iae"], r["u_l2sq"]) for r in feasible], dtype=float).reshape(-1, 2)
    mask = pareto_mask(points) if len(points) else np.zeros(0, bool)
    on = {r["trial"] for r, m in zip(feasible, mask) if m}
    return [{**r, "on_front": r["trial"] in on} for r in trials], points


def optuna_front_agrees(optuna_front: dict, front_rows: list[dict], penalty: float) -> bool:
    """The sweeper's Pareto set (optuna's best_trials) minus penalty points equals our front of feasible trials."""
    theirs = sorted(tuple(s["values"]) for s in optuna_front.get("solutions", []) if s["values"][0] < penalty)
    ours = sorted((r["iae"], r["u_l2sq"]) for r in front_rows)
    return sorted(set(theirs)) == sorted(set(ours))


PROPOSED = {"so3": "agat_lie", "s2": "agat_exact"}
"""The paper's law in each family: the verdicts compare it with every other law of the study."""


def experiment_summary(family: str, experiment: str, studies: dict, reference: list[float]) -> dict:
    """summary.json's body for one experiment: per law its counts, front, hypervolume and paper point; the verdicts."""
    import numpy as np

    from ..analysis.tuning import compare_fronts, coverage, front, hypervolume

    laws, fronts = {}, {}
    for law, st in studies.items():
        pts = st["points"]
        f = front(pts) if len(pts) else np.zeros((0, 2))
        fronts[law] = f
        laws[law] = {
            "n_trials": len(st["records"]), "n_feasible": int(len(pts)), "front_size": int(len(f)),
            "hypervolume": hypervolume(f, reference), "min_error": float(f[:, 0].min()) if len(f) else None,
            "min_effort": float(f[:, 1].min()) if len(f) else None,
            "infeasible_reasons": _reason_counts(st["records"]),
            # the tracking error at the horizon over the front's trials: a front of runs that did not track shows here
            "front_final_error": ([min(r["e_end"] for r in st["front_rows"]), max(r["e_end"] for r in st["front_rows"])]
                                  if st["front_rows"] else None),
            "paper_gains": st["paper"], "optuna_front_agrees": st["optuna_agrees"],
            # the paper's gains weakly dominated by a tuned point (≤ on both objectives): tuning found no worse gains
            "paper_dominated": (coverage(f, [[st["paper"]["iae"], st["paper"]["u_l2sq"]]]) == 1.0
                                if st["paper"]["feasible"] and len(f) else None),
            "sweeper": st["sweeper"], "config": st["config"],
        }
    proposed = PROPOSED.get(family)
    verdicts = {}
    if proposed in fronts:
        for other in fronts:
            if other != proposed:
                v = compare_fronts(fronts[proposed], fronts[other])
                verdicts[f"{proposed}_vs_{other}"] = {"a": proposed, "b": other, **v}
    return {"experiment": experiment, "family": family, "reference_point": list(map(float, reference)),
            "reference_point_units": "(∫e dt, ∫|u|² dt) in the family's units", "laws": laws, "verdicts": verdicts}


def _reason_counts(records: list[dict]) -> dict:
    out: dict = {}
    for r in records:
        if not r["feasible"]:
            key = "peak |u| above the cap" if r["reason"].startswith("peak") else r["status"]
            out[key] = out.get(key, 0) + 1
    return dict(sorted(out.items()))


def write_csv(path: Path, rows: list[dict]) -> None:
    import pandas as pd

    frame = pd.DataFrame(rows)
    io.atomic_write(path, lambda p: frame.to_csv(p, index=False, float_format="%.10g", lineterminator="\n"))


def sweeper_versions() -> dict:
    """The versions of the optimiser's packages (beside ``provenance()``'s, which every stage records)."""
    from importlib import metadata

    return {name: metadata.version(name) for name in ("hydra-optuna-sweeper", "optuna")}


# ---------------------------------------------------------------------------------------------------- stage --
def tune_names(args: list[str]) -> list[str]:
    names = [a for a in args if "=" not in a]
    if not names:
        names = sorted(p.stem for p in (CONF_DIR / "tune").glob("*.yaml"))
    options = sorted(p.stem for p in (CONF_DIR / "tune").glob("*.yaml"))
    for n in names:
        if n not in options:
            raise ConfigError("tune", n, "no such search space", f"choose one of {', '.join(options)} (conf/tune/)")
    return names


def run(args: list[str]) -> Path:
    """Every study of the tune files named in ``args`` (default: all of conf/tune/), with the Hydra overrides of
    ``args`` (``key=value``) applied to each; writes ``<results_dir>/tune``. Returns that folder."""
    from .config import results_dir

    overrides = [a for a in args if "=" in a]
    names = tune_names(args)
    workers = io.workers()
    plans = []
    for name in names:  # every check before anything is written
        base = compose_study([f"tune={name}", *overrides], sweep=False)
        root = results_dir(base.get("results_dir"))
        for experiment in base["tune"]["experiments"]:
            for law in base["tune"]["laws"]:
                ov = [f"tune={name}", f"experiment={experiment}", f"controller={law}", *overrides]
                plain = compose_study(ov, sweep=False)
                run_spec(trial_run_config(plain)[0])
                plans.append((name, experiment, law, ov, plain))
    target = root / "tune"
    with io.output_lock(root, target):
        io.remove_stale(root, ["tune"])  # what an interrupted run left aside (it never replaced results/tune)
        with io.staged_dir(target) as staged:
            _run_studies(plans, staged, workers)
    return target


_STUDIES: list = []
"""The planned studies of ``_run_studies`` and their sweep folders, inherited by its forked workers (by index)."""


def _study(i: int) -> dict:
    """The planned study ``_STUDIES[i]``: its paper point (the experiment's own gains), its trials and the sweeper's
    Pareto set (``sweep_study``), and the sweeper's settings."""
    (_, experiment, law, ov, plain), work = _STUDIES[i]
    paper, _ = evaluate({**plain, "tune": {**plain["tune"], "gains": {k: None for k in plain["tune"]["gains"]}}})
    trials, optuna_front = sweep_study(ov, work / f"{experiment}-{law}")
    return {"paper": paper, "trials": trials, "optuna_front": optuna_front, "sweeper": sweeper_settings(ov)}


def _run_studies(plans: list, staged: Path, workers: int = 1) -> None:
    """Every planned study, its outputs written into ``staged`` (swapped in by the caller's ``io.staged_dir``). The
    studies are independent (each its own sampler and seed, its trials one after the other), so ``workers`` forked
    processes share them (``io.forked_map``) and the bytes do not depend on how many."""
    from ..plots.tuning import fronts_figure
    from .provenance import provenance

    global _STUDIES
    work = Path(tempfile.mkdtemp(prefix=".sweep-", dir=staged))
    by_experiment: dict = {}
    _STUDIES = [(plan, work) for plan in plans]
    try:
        for (_, experiment, law, ov, plain), done in zip(plans, io.forked_map(_study, range(len(plans)), workers)):
            family = plain["experiment"]["manifold"]
            penalty = float(plain["tune"]["penalty"])
            records, points = study_records(done["trials"], penalty)
            front_rows = [r for r in records if r["on_front"]]
            run_plain, _ = trial_run_config({**plain, "tune": {**plain["tune"], "gains": {}}})
            by_experiment.setdefault(experiment, {"family": family, "reference": plain["tune"]["reference_point"],
                                                  "studies": {}})["studies"][law] = {
                "records": records, "points": points, "front_rows": front_rows,
                "paper": {"gains": {k: run_plain["controller"].get(k) for k in ("kp", "p", "f_diss")},
                          **done["paper"].record()},
                "optuna_agrees": optuna_front_agrees(done["optuna_front"], front_rows, penalty),
                "sweeper": done["sweeper"], "config": {k: v for k, v in plain.items() if k != "tune"} | {
                    "tune": {k: v for k, v in plain["tune"].items() if k != "gains"}},
            }
            n_feasible = sum(r["feasible"] for r in records)
            print(f"{experiment}/{law}: {len(records)} trials, {n_feasible} feasible, {len(front_rows)} on the front",
                  flush=True)  # print: Hydra's job logging (disabled for the trials) silences this module's logger
    finally:
        _STUDIES = []
    shutil.rmtree(work)
    for experiment, ex in by_experiment.items():
        out = staged / experiment
        out.mkdir()
        pareto_rows = []
        for law, st in ex["studies"].items():
            write_csv(out / f"trials_{law}.csv", st["records"])
            pareto_rows += [{"law": law, **r} for r in st["front_rows"]]
        write_csv(out / "pareto.csv", pareto_rows)
        summary = experiment_summary(ex["family"], experiment, ex["studies"], ex["reference"])
        summary["provenance"] = provenance()
        summary["provenance"]["packages"].update(sweeper_versions())
        io.save_figure(fronts_figure(summary, {law: st["points"] for law, st in ex["studies"].items()}),
                       out / "fronts")
        io.write_json(out / "summary.json", summary)


def compare_outputs(a: Path, b: Path) -> dict:
    """The distance between two tune outputs (e.g. two seeds): per experiment and law, the ε-indicators of the two
    Pareto sets both ways (``analysis.tuning.epsilon_indicator``: the factor one front needs to cover the other) and
    their hypervolumes. Reads ``<a>/<experiment>/pareto.csv`` and ``summary.json``; writes nothing."""
    import numpy as np
    import pandas as pd

    from ..analysis.tuning import epsilon_indicator

    out: dict = {}
    for exp_dir in sorted(p for p in Path(a).iterdir() if (p / "pareto.csv").is_file()):
        other = Path(b) / exp_dir.name
        if not (other / "pareto.csv").is_file():
            continue
        fa, fb = (pd.read_csv(d / "pareto.csv") for d in (exp_dir, other))
        sa, sb = (io.read_json(d / "summary.json") for d in (exp_dir, other))
        for law in sa["laws"]:
            pa = fa[fa["law"] == law][["iae", "u_l2sq"]].to_numpy() if len(fa) else np.zeros((0, 2))
            pb = fb[fb["law"] == law][["iae", "u_l2sq"]].to_numpy() if len(fb) else np.zeros((0, 2))
            out.setdefault(exp_dir.name, {})[law] = {
                "eps_ab": epsilon_indicator(pa, pb), "eps_ba": epsilon_indicator(pb, pa),
                "hypervolume": [sa["laws"][law]["hypervolume"], sb["laws"].get(law, {}).get("hypervolume")]}
    return out


def cli(argv: list[str] | None = None) -> None:
    args = list(sys.argv[1:] if argv is None else argv)
    if args[:1] == ["--compare"]:
        if len(args) != 3:
            print("usage: python -m pipeline.stages.tune --compare <tune folder> <other tune folder>", file=sys.stderr)
            sys.exit(2)
        print(io.dumps_json(compare_outputs(Path(args[1]), Path(args[2]))), end="")
        return
    try:
        out = run(args)
    except (ConfigError, io.Locked) as err:
        print(f"error: {err}", file=sys.stderr)
        sys.exit(2)
    print(f"wrote {out}")


if __name__ == "__main__":
    cli()

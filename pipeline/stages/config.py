"""Structured configs (Hydra 1.3 schema) and the one boundary where a composed config becomes a typed ``RunSpec`` or
``SweepSpec`` (``pipeline.spec``).

The library below the stages never sees Hydra or OmegaConf: it receives frozen dataclasses and numpy arrays. The
family-specific parts of a run (experiment, inertia, gains) are parsed by the family itself (``Family`` protocol),
so every check runs here, before a stage writes anything.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, List, Mapping, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, ListConfig, OmegaConf

from ..families import FAMILIES, LAWS, VARIANTS
from ..spec import (
    POLICIES, SOLVER_METHODS, ConfigError, ControllerSpec, RunSpec, SolverSpec, SweepGridSpec, SweepSpec, choice,
    finite_number, names, positive, positive_int, vector,
)


# ------------------------------------------------------------------------------------------------ Hydra schema --
@dataclass
class SolverConfig:
    name: str = "dop853"
    method: str = "DOP853"
    rtol: float = 1e-10
    atol: float = 1e-12
    reproject_every: float = 0.5  # s: chunk length for implicit methods (projection between chunks)
    max_step: float = 0.05  # s: bounds the dense-output interpolation error on the output grid


@dataclass
class ControllerConfig:
    name: str = MISSING
    law: str = "agat"  # agat | agat_lie | bullo_murray
    variant: str = "exact"  # exact | printed (law agat)
    kp: float = MISSING
    f_diss: Any = MISSING  # a number (S², L) or a list (diagonal, SO(3))
    u_max: float = 1e6
    p: Optional[List[float]] = None  # diagonal of P in ψ(E) = tr(P(I − E)) (SO(3))


@dataclass
class RunConfig:
    experiment: Any = MISSING
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    solver: SolverConfig = field(default_factory=SolverConfig)
    inertia: Any = None
    horizon: float = 20.0
    output_dt: float = 0.001
    initial_state_policy: str = "project"
    results_dir: str = "results"
    run_id: str = "${experiment.name}-${controller.name}"
    progress: bool = True


def register_schema() -> None:
    ConfigStore.instance().store(name="base_config", node=RunConfig)


register_schema()


def to_plain(cfg: Any) -> Any:
    """OmegaConf node → plain Python containers (resolved); plain input passes through."""
    if isinstance(cfg, (DictConfig, ListConfig)):
        return OmegaConf.to_container(cfg, resolve=True, throw_on_missing=False)
    return cfg


# ---------------------------------------------------------------------------------------------------- boundary --
def solver_spec(node: Mapping) -> SolverSpec:
    method = choice("solver.method", node.get("method"), SOLVER_METHODS)
    return SolverSpec(
        name=str(node.get("name", method.lower())),
        method=method,
        rtol=positive("solver.rtol", node.get("rtol")),
        atol=positive("solver.atol", node.get("atol")),
        reproject_every=positive("solver.reproject_every", node.get("reproject_every", 0.5)),
        max_step=positive("solver.max_step", node.get("max_step", 0.05)),
    )


def controller_spec(node: Mapping) -> ControllerSpec:
    law = choice("controller.law", node.get("law"), tuple(LAWS))
    variant = str(node.get("variant", "exact"))
    if law == "agat":
        variant = choice("controller.variant", variant, VARIANTS)
    kp = positive("controller.kp", node.get("kp"))
    raw_f = node.get("f_diss")
    if isinstance(raw_f, (list, tuple)):
        f_diss: Any = vector("controller.f_diss", raw_f, len(raw_f))
        worst = max(f_diss) if f_diss else 0.0
    else:
        f_diss = finite_number("controller.f_diss", raw_f)
        worst = f_diss
    if worst > 0:
        raise ConfigError(
            "controller.f_diss", raw_f, "not dissipative: ⟨F_diss v, v⟩ ≤ 0 needs F_diss ≤ 0", "use a value ≤ 0"
        )
    p = node.get("p")
    p_t = vector("controller.p", p, 3) if p is not None else None
    if p_t is not None and min(p_t) <= 0:
        raise ConfigError("controller.p", p, "P must be positive definite (all diagonal entries > 0)")
    return ControllerSpec(
        name=str(node.get("name")),
        law=law,
        variant=variant,
        kp=kp,
        f_diss=f_diss,
        u_max=positive("controller.u_max", node.get("u_max")),
        p=p_t,
    )


def run_spec(cfg: Any) -> RunSpec:
    """Composed config (DictConfig or plain dict) → ``RunSpec``. Raises ``ConfigError`` on any bad value, including
    the family's own checks (experiment, inertia, gains)."""
    plain = to_plain(cfg)
    exp = plain.get("experiment")
    if not isinstance(exp, Mapping):
        raise ConfigError("experiment", exp, "no experiment selected", "pass experiment=<name>, see conf/experiment/")
    family = choice("experiment.manifold", exp.get("manifold"), tuple(FAMILIES))
    horizon = positive("horizon", plain.get("horizon"))
    output_dt = positive("output_dt", plain.get("output_dt"))
    if output_dt > horizon:
        raise ConfigError("output_dt", output_dt, f"larger than the horizon {horizon}", "choose output_dt ≤ horizon")
    controller = controller_spec(plain.get("controller") or {})
    fam = FAMILIES[family]
    if controller.law not in fam.LAWS:
        raise ConfigError(
            "controller", controller.name, f"law {controller.law!r} is not defined on {family}",
            f"choose one of the controllers with law in {fam.LAWS}",
        )
    return RunSpec(
        run_id=str(plain.get("run_id")),
        family=family,
        experiment=fam.parse_experiment(exp),
        controller=controller,
        solver=solver_spec(plain.get("solver") or {}),
        horizon=horizon,
        output_dt=output_dt,
        initial_state_policy=choice("initial_state_policy", plain.get("initial_state_policy"), POLICIES),
        inertia=fam.parse_inertia(plain.get("inertia")),
        gains=fam.parse_gains(controller),
    )


def sweep_spec(node: Mapping) -> SweepSpec:
    """The ``sweep`` config node → ``SweepSpec`` (raises ``ConfigError`` naming the key)."""
    node = to_plain(node) or {}
    grid = node.get("grid")
    grid_spec = None
    if grid:
        grid_spec = SweepGridSpec(
            laws=names("sweep.grid.laws", grid.get("laws")),
            kp=tuple(positive(f"sweep.grid.kp[{i}]", v) for i, v in enumerate(grid.get("kp") or [])),
            f_diss=tuple(finite_number(f"sweep.grid.f_diss[{i}]", v) for i, v in enumerate(grid.get("f_diss") or [])),
            n=positive_int("sweep.grid.n", grid.get("n")),
        )
        if not grid_spec.kp or not grid_spec.f_diss:
            raise ConfigError("sweep.grid", grid, "needs non-empty kp and f_diss lists", "or set sweep.grid=null")
        if max(grid_spec.f_diss) > 0:
            raise ConfigError("sweep.grid.f_diss", list(grid_spec.f_diss), "not dissipative (needs every value ≤ 0)")
    max_steps = node.get("max_steps")
    return SweepSpec(
        name=str(node.get("name")),
        experiment=str(node.get("experiment")),
        laws=names("sweep.laws", node.get("laws")),
        n=positive_int("sweep.n", node.get("n")),
        seed=positive_int("sweep.seed", node.get("seed")),
        velocity_std=positive("sweep.velocity_std", node.get("velocity_std")),
        horizon=positive("sweep.horizon", node.get("horizon")),
        tol=positive("sweep.tol", node.get("tol")),
        method=choice("sweep.method", node.get("method", "dop853"), ("dop853", "dopri5")),
        rtol=positive("sweep.rtol", node.get("rtol")),
        atol=positive("sweep.atol", node.get("atol")),
        max_steps=None if max_steps is None else positive_int("sweep.max_steps", max_steps),
        chunk=positive_int("sweep.chunk", node.get("chunk", 20000)),
        grid=grid_spec,
    )

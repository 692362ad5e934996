"""Stage ``report``: results/REPORT.md, the page a reviewer reads first.

    python -m pipeline.stages.report

For every run: its figures, its metrics row and a verdict computed from the metrics; then the tables other stages
wrote (e.g. the SO(3) control-effort comparison, basin-study summaries), the errata, and the commands that
regenerate each item. Every number in the report is read from results/ — no sentence about a number is hand-written.

metrics.json must be a JSON object with a complete record for every run of conf/pipeline.yaml, and every meta.json and
summary.json it reads must be valid: otherwise one line names the file and REPORT.md is left as it was (exit 2).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..analysis.run_metrics import METRIC_KEYS
from ..plots.tables import fmt, to_markdown
from ..sim.batch import OUTCOMES
from . import io
from .results import PIPELINE, REPO, BadInput, fail, pipeline_runs, read_json_file

COLUMNS = [k for k in METRIC_KEYS if k != "config_hash"]


def verdict(run_id: str, rec: dict, u_max: float | None = None) -> str:
    """One sentence from a metrics record (pure; every number comes from ``rec``)."""
    status = rec["status"]
    last = next((rec[f"error_t{w}"] for w in (20, 10, 5, 2, 1) if rec.get(f"error_t{w}") is not None), None)
    last_t = next((w for w in (20, 10, 5, 2, 1) if rec.get(f"error_t{w}") is not None), None)
    if status == "breakdown":
        s = f"**{run_id}**: breakdown at t = {fmt(rec['t_end'])} s"
        s += f", |u| reached u_max = {fmt(u_max)}" if u_max is not None else ""
        if last is not None:
            s += f"; tracking error {fmt(last)} at t = {last_t} s before it"
        return s + "."
    if status == "solver_failed":
        return f"**{run_id}**: the solver failed at t = {fmt(rec['t_end'])} s."
    if rec.get("t_settle") is not None:
        return (f"**{run_id}**: converges — tracking error below 1e-3 from t = {fmt(rec['t_settle'])} s on; "
                f"peak |u| = {fmt(rec['u_peak'])}, ∫|u|² dt = {fmt(rec['u_l2sq'])}.")
    return (f"**{run_id}**: runs to t = {fmt(rec['t_end'])} s but does not settle below 1e-3 — tracking error "
            f"{fmt(rec['error_t1'])} at t = 1 s, {fmt(last)} at t = {last_t} s; peak |u| = {fmt(rec['u_peak'])}.")


def _rounded(x, digits: int = 6):
    return [_rounded(v, digits) for v in x] if isinstance(x, list) else round(x, digits)


def _fraction(cell: dict) -> str:
    lo, hi = cell["wilson95"]
    return f"{fmt(cell['fraction'])} [{fmt(lo)}, {fmt(hi)}]"


def basin_verdict(name: str, law: str, rec: dict) -> str:
    """One line per law of a basin study: converged k/n with its 95 % Wilson interval, and the other classes."""
    fr = rec["fractions"]
    n = sum(v["count"] for v in fr.values())
    conv = fr["converged"]
    lo, hi = conv["wilson95"]
    sl = rec.get("step_limited") or 0
    rest = f"breakdown {fr['breakdown']['count']}, not converged {fr['not_converged']['count']}"
    if sl:
        rest += f" ({sl} of them stopped by sweep.max_steps)"
    return (f"**{name} / {law}**: converged from {conv['count']} of {n} sampled initial states "
            f"(95 % Wilson [{fmt(lo)}, {fmt(hi)}]); {rest}.")


def basin_section(name: str, summary: dict, figures_dir: Path, report_dir: Path) -> list[str]:
    """Fractions of each outcome with 95 % Wilson intervals per law, from a sweep's summary.json."""
    cfg = (summary.get("config") or {}).get("sweep", {})
    lines = [f"### {name}", "",
             f"{summary.get('n')} initial states per law (seed {summary.get('seed')}), horizon {fmt(cfg.get('horizon'))} s, "
             f"reference and gains of `{cfg.get('experiment')}`. Regenerate: `dvc repro sweep@{name}` or "
             f"`python -m pipeline.stages.sweep sweep={name} sweep.n=<n>`. `not_converged` includes the rows stopped by "
             f"`sweep.max_steps` (column step_limited).", ""]
    header = ["law", *[f"{o} [95% CI]" for o in OUTCOMES], "step_limited", "median peak |u|"]
    rows = []
    for law, rec in (summary.get("laws") or {}).items():
        rows.append([law, *[_fraction(rec["fractions"][o]) for o in OUTCOMES], rec.get("step_limited"),
                     (rec.get("peak_u_quantiles") or {}).get("q50")])
    lines += [to_markdown(header, rows), ""]
    if figures_dir.exists():
        rel = Path("sweeps") / name / "figures"
        lines += [f"![{p.stem}]({rel / p.name})" for p in sorted(figures_dir.glob("*.png"))] + [""]
    return lines


SUMMARY_KEYS = {"laws": dict, "n": int, "seed": int, "config": dict}


def check_inputs(results: Path, runs: list[str]) -> dict:
    """metrics.json with every pinned run's full record; readable meta.json (optional) and summary.json files."""
    path = results / "metrics.json"
    metrics = read_json_file(path, need={})
    missing = [r for r in runs if not isinstance(metrics.get(r), dict)]
    if missing:
        raise BadInput(f"{path}: no metrics for {len(missing)} of the {len(runs)} runs of conf/pipeline.yaml "
                       f"({', '.join(missing[:4])}{', …' if len(missing) > 4 else ''}); run "
                       f"`python -m pipeline.stages.metrics` (or `dvc repro metrics`)")
    for r in runs:
        lacking = [k for k in METRIC_KEYS if k not in metrics[r]]
        if lacking:
            raise BadInput(f"{path}: run {r} lacks {', '.join(lacking)}; rerun `python -m pipeline.stages.metrics`")
        meta = results / "runs" / r / "meta.json"
        if meta.exists():
            read_json_file(meta, need={})
    if (results / "sweeps").exists():
        for s in sorted((results / "sweeps").glob("*/summary.json")):
            summary = read_json_file(s, need=SUMMARY_KEYS)
            for law, rec in summary["laws"].items():
                fr = rec.get("fractions") if isinstance(rec, dict) else None
                if not isinstance(fr, dict) or any(not isinstance(fr.get(o), dict) or "wilson95" not in fr[o]
                                                   for o in OUTCOMES):
                    raise BadInput(f"{s}: law {law!r} lacks its outcome fractions")
    return metrics


def build_report(results: Path, figures: Path, errata: Path, runs: list[str]) -> str:
    metrics = check_inputs(results, runs)
    lines = [
        "# agat — reproduction report",
        "",
        "Generated by `python -m pipeline.stages.report` (DVC stage `report`) from `results/metrics.json`, the run folders",
        "and the figures. Regenerate everything with `make reproduce`; one run with",
        "`python -m pipeline.stages.simulate experiment=<experiment> controller=<controller>`.",
        "",
        "## Verdicts",
        "",
    ]
    metas = {}
    for run_id in runs:
        meta_path = results / "runs" / run_id / "meta.json"
        metas[run_id] = io.read_json(meta_path) if meta_path.exists() else {}
        u_max = (metas[run_id].get("config") or {}).get("controller", {}).get("u_max")
        if run_id in metrics:
            lines.append(f"- {verdict(run_id, metrics[run_id], u_max)}")
    sweeps = sorted((results / "sweeps").glob("*/summary.json")) if (results / "sweeps").exists() else []
    for path in sweeps:
        summary = io.read_json(path)
        for law, rec in (summary.get("laws") or {}).items():
            lines.append(f"- {basin_verdict(path.parent.name, law, rec)}")
    lines += ["", "## Metrics", "", to_markdown(["run"] + COLUMNS, [[r] + [metrics[r][k] for k in COLUMNS]
                                                                      for r in runs if r in metrics]), ""]
    lines += ["## Runs", ""]
    for run_id in runs:
        if run_id not in metrics:
            continue
        exp, ctrl = run_id.split("-", 1)
        meta = metas[run_id]
        lines += [f"### {run_id}", "", f"Regenerate: `dvc repro simulate@{run_id}` or "
                  f"`python -m pipeline.stages.simulate experiment={exp} controller={ctrl}`; config hash "
                  f"`{metrics[run_id]['config_hash']}`.", ""]
        for c in meta.get("initial_state_corrections") or []:
            lines.append(f"- initial state corrected: `{c['key']}` {c['given']} → "
                         f"{_rounded(c['used'])} (moved {fmt(c['distance'])})")
        lines += ["", "| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS),
                  "| " + " | ".join(fmt(metrics[run_id][k]) for k in COLUMNS) + " |", ""]
        for png in sorted(figures.glob(f"{run_id}_*.png")):
            lines.append(f"![{png.stem}](../{figures.name}/{png.name})")
        lines.append("")
    extra_tables = sorted((results / "tables").glob("*.md"))
    extra_tables = [t for t in extra_tables if t.name != "metrics.md"]
    if extra_tables:
        lines += ["## Further tables", ""]
        for t in extra_tables:
            lines += [f"### {t.stem}", "", t.read_text(encoding="utf-8"), ""]
    group_pngs = [p for p in sorted(figures.glob("*.png")) if not any(p.name.startswith(f"{r}_") for r in runs)]
    if group_pngs:
        lines += ["## Comparison figures", ""] + [f"![{p.stem}](../{figures.name}/{p.name})" for p in group_pngs] + [""]
    if sweeps:
        lines += ["## Basin studies", ""]
        for path in sweeps:
            lines += basin_section(path.parent.name, io.read_json(path), figures_dir=path.parent / "figures",
                                   report_dir=results)
    if errata.exists():
        text = errata.read_text(encoding="utf-8").split("\n", 1)[1]
        lines += ["## Errata (from ERRATA.md)", "", text.strip(), ""]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--results", default=str(REPO / "results"), help="default: <repo>/results")
    ap.add_argument("--figures", default=str(REPO / "figures"), help="default: <repo>/figures")
    ap.add_argument("--errata", default=str(REPO / "ERRATA.md"), help="default: <repo>/ERRATA.md")
    ap.add_argument("--pipeline", default=str(PIPELINE), help="the list of runs (default: <repo>/conf/pipeline.yaml)")
    args = ap.parse_args(argv)
    results = Path(args.results)
    if not (results / "metrics.json").exists():
        print(f"error: {results / 'metrics.json'} does not exist; run `python -m pipeline.stages.metrics` "
              f"(or `dvc repro`) first", file=sys.stderr)
        return 2
    try:
        text = build_report(results, Path(args.figures), Path(args.errata), pipeline_runs(args.pipeline))
        with io.output_lock(results, results / "REPORT.md"):
            io.remove_stale(results, ["REPORT.md"])
            io.write_text(results / "REPORT.md", text)
    except (BadInput, io.Locked) as err:
        return fail(err)
    print(f"wrote {results / 'REPORT.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

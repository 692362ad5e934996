"""`make bench` epilogue: one line per benchmark from pytest-benchmark's JSON — mean wall time and the figures each
benchmark records in ``extra_info`` (states/s, accepted steps, peak memory, …).

    python -m pipeline.stages.bench_report .benchmarks/last.json
"""
from __future__ import annotations

import json
import sys
from pathlib import Path


def _num(v) -> str:
    return f"{v:.3g}" if isinstance(v, (int, float)) and not isinstance(v, bool) else ("–" if v is None else str(v))


def target_rows(report: dict) -> list[str]:
    """The targets table: one row per benchmark that records ``what``/``measured``/``target`` — measured / target
    (baseline, speed-up) and whether the target is met."""
    out = ["| what | measured | target | baseline (same run) | met |", "|---|---|---|---|---|"]
    for b in sorted(report.get("benchmarks", []), key=lambda b: b["name"]):
        e = b.get("extra_info", {})
        if "what" not in e:
            continue
        unit = e.get("unit", "")
        base = e.get("baseline")
        speed = f" (×{base / e['measured']:.3g})" if isinstance(base, (int, float)) and e["measured"] else ""
        extra = ""
        if "later_process_s" in e:
            extra = f"; later process {_num(e['later_process_s'])} s / ≤ {_num(e['later_target_s'])} s"
        out.append(f"| {e['what']} | {_num(e['measured'])} {unit}{extra} | ≤ {_num(e['target'])} {unit} | "
                   f"{_num(base)} {unit if base is not None else ''}{speed} | {'yes' if e.get('met') else 'NO'} |")
    return out


def lines(report: dict) -> list[str]:
    out = []
    for b in sorted(report.get("benchmarks", []), key=lambda b: b["name"]):
        extra = ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                          for k, v in sorted(b.get("extra_info", {}).items()))
        out.append(f"{b['name']:<55} mean {b['stats']['mean']:>10.4g} s" + (f"   {extra}" if extra else ""))
    return out


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1 or not Path(argv[0]).is_file():
        print("usage: python -m pipeline.stages.bench_report <pytest-benchmark json>", file=sys.stderr)
        return 2
    report = json.loads(Path(argv[0]).read_text())
    print("\n".join(lines(report)))
    rows = target_rows(report)
    if len(rows) > 2:
        print("\nTargets (measured / target, baseline = the pipeline before the compiled core, same run):")
        print("\n".join(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())

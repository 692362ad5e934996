"""`make bench` epilogue: one line per benchmark from pytest-benchmark's JSON — mean wall time and the figures each
benchmark records in ``extra_info`` (states/s, accepted steps, peak memory, …).

    python -m pipeline.stages.bench_report .benchmarks/last.json
"""
from __future__ import annotations

import json
import sys
from pathlib import Path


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
    print("\n".join(lines(json.loads(Path(argv[0]).read_text()))))
    return 0


if __name__ == "__main__":
    sys.exit(main())

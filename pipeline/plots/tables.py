"""Plain formatters for result tables (CSV, Markdown, LaTeX) without optional pandas extras."""
from __future__ import annotations

import math
from typing import Sequence


def fmt(value) -> str:
    if value is None:
        return "–"
    if isinstance(value, float):
        if not math.isfinite(value):
            return "–"
        if value == 0:
            return "0"
        a = abs(value)
        return f"{value:.3e}" if (a < 1e-3 or a >= 1e5) else f"{value:.4g}"
    return str(value)


def to_markdown(header: Sequence[str], rows: Sequence[Sequence]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(fmt(v) for v in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def _tex_escape(s: str) -> str:
    return s.replace("\\", r"\textbackslash{}").replace("_", r"\_").replace("%", r"\%").replace("&", r"\&")


def to_latex(header: Sequence[str], rows: Sequence[Sequence]) -> str:
    out = [r"\begin{tabular}{" + "l" + "r" * (len(header) - 1) + "}", r"\hline",
           " & ".join(_tex_escape(h) for h in header) + r" \\", r"\hline"]
    for row in rows:
        out.append(" & ".join(_tex_escape(fmt(v)) for v in row) + r" \\")
    out += [r"\hline", r"\end{tabular}"]
    return "\n".join(out) + "\n"


def to_csv(header: Sequence[str], rows: Sequence[Sequence]) -> str:
    def cell(v):
        if v is None or (isinstance(v, float) and not math.isfinite(v)):
            return ""
        return repr(v) if isinstance(v, float) else str(v)

    return "\n".join([",".join(header)] + [",".join(cell(v) for v in row) for row in rows]) + "\n"

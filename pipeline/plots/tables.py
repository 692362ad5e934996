"""Plain formatters for result tables (CSV, Markdown, LaTeX) without optional pandas extras."""
from __future__ import annotations

import csv
import io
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


TEX_SPECIAL = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_", "{": r"\{",
               "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}"}
"""LaTeX's ten special characters and their text-mode spellings."""


def _tex_escape(s: str) -> str:
    """``s`` as LaTeX text: each of ``\\ & % $ # _ { } ~ ^`` replaced by its escape (one pass, so the braces an escape
    introduces are not escaped again)."""
    return "".join(TEX_SPECIAL.get(c, c) for c in s)


def to_latex(header: Sequence[str], rows: Sequence[Sequence]) -> str:
    out = [r"\begin{tabular}{" + "l" + "r" * (len(header) - 1) + "}", r"\hline",
           " & ".join(_tex_escape(h) for h in header) + r" \\", r"\hline"]
    for row in rows:
        out.append(" & ".join(_tex_escape(fmt(v)) for v in row) + r" \\")
    out += [r"\hline", r"\end{tabular}"]
    return "\n".join(out) + "\n"


def to_csv(header: Sequence[str], rows: Sequence[Sequence]) -> str:
    """RFC 4180 CSV (the csv module: a cell with a comma, quote or newline is quoted); floats as ``repr`` (round
    trip), None and non-finite numbers as empty cells."""
    def cell(v):
        if v is None or (isinstance(v, float) and not math.isfinite(v)):
            return ""
        return repr(v) if isinstance(v, float) else str(v)

    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    writer.writerows([cell(v) for v in row] for row in rows)
    return buf.getvalue()

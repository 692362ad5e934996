"""Table writers (issue 13, item 6): CSV through the csv module reads back aligned in pandas whatever the run names
hold; the LaTeX escaper covers all ten special characters."""
import io
import math
import re

import pandas as pd

from pipeline.plots.tables import TEX_SPECIAL, _tex_escape, to_csv, to_latex


def test_csv_with_commas_quotes_and_newlines_reads_back_aligned():
    """Multirun run names such as `controller.kp=1,horizon=0.5` contain commas: pandas reads every row back with
    the header's width, the names intact and the numbers exact (repr round trip); None/NaN become empty cells."""
    names = ["controller.kp=1,horizon=0.5", 'say "hi"', "two\nlines", "plain"]
    rows = [[n, 0.1 * (i + 1), None if i == 2 else i] for i, n in enumerate(names)]
    rows[3][1] = float("nan")
    text = to_csv(["run", "x", "k"], rows)
    frame = pd.read_csv(io.StringIO(text))
    assert list(frame.columns) == ["run", "x", "k"] and len(frame) == 4
    assert frame["run"].tolist() == names
    assert frame["x"].tolist()[:3] == [0.1, 0.2, 0.30000000000000004] and math.isnan(frame["x"][3])
    assert math.isnan(frame["k"][2]) and frame["k"][0] == 0


def _unescape(tex: str) -> str:
    """Inverse of the escapes (an independent reading of LaTeX's text-mode spellings)."""
    inverse = {r"\textbackslash{}": "\\", r"\textasciitilde{}": "~", r"\textasciicircum{}": "^"}
    return re.sub(r"\\text(?:backslash|asciitilde|asciicircum)\{\}|\\([&%$#_{}])",
                  lambda m: inverse.get(m.group(0), m.group(1)), tex)


def test_latex_escaper_covers_the_ten_special_characters():
    """Every one of `\\ & % $ # _ { } ~ ^` is escaped, no special character survives unescaped in the output, and
    unescaping gives the input back (one pass: the braces of \\textbackslash{} are not escaped again)."""
    assert set(TEX_SPECIAL) == set("\\&%$#_{}~^")
    s = r"a_b & 50% $x$ #1 {y} ~z ^w \q"
    tex = _tex_escape(s)
    bare = re.sub(r"\\text(?:backslash|asciitilde|asciicircum)\{\}|\\[&%$#_{}]", "", tex)
    assert not set(bare) & set("\\&%$#_{}~^"), bare
    assert _unescape(tex) == s
    table = to_latex(["run_id", "u"], [["s2_run1-agat#1", 1.0]])
    assert r"run\_id" in table and r"s2\_run1-agat\#1" in table

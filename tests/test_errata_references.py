"""ERRATA.md names the test that decided each entry: every `tests/….py` it names exists and every `::test_name`
(bare `::name` refers to the file named last before it) is a test function of that file."""
import ast
import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
REF = re.compile(r"(tests/[\w/]+\.py)?::(test_\w+)|(tests/[\w/]+\.py)")


def _functions(path: Path) -> set[str]:
    return {n.name for n in ast.walk(ast.parse(path.read_text(encoding="utf-8"))) if isinstance(n, ast.FunctionDef)}


def test_every_test_named_in_errata_exists():
    text = (REPO / "ERRATA.md").read_text(encoding="utf-8")
    current, missing, n = None, [], 0
    for m in REF.finditer(text):
        file_ = m.group(1) or m.group(3)
        if file_:
            current = file_
            if not (REPO / file_).exists():
                missing.append(file_)
                continue
        if m.group(2):
            n += 1
            assert current is not None, f"::{m.group(2)} before any file"
            if (REPO / current).exists() and m.group(2) not in _functions(REPO / current):
                missing.append(f"{current}::{m.group(2)}")
    assert n > 50 and not missing, missing

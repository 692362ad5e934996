"""Stage ``sweep_figures``: a missing study is refused with one line and exit status 2."""
from pipeline.stages import sweep_figures


def test_missing_study_is_one_line_exit_2(tmp_path, capsys):
    assert sweep_figures.main(["--sweep", str(tmp_path / "none"), "--out", str(tmp_path / "f")]) == 2
    assert "summary.json missing" in capsys.readouterr().err

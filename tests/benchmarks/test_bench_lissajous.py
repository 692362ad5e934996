"""Benchmark: one full Lissajous run (run 2, exact law, T = 20 s, 1 ms output grid) through pipeline.stages.simulate.run.
Runs only under `make bench` (pytest is configured with --benchmark-skip)."""
import warnings
from pathlib import Path

from hydra import compose, initialize_config_dir

from pipeline.stages.config import to_plain
from pipeline.stages.simulate import run

CONF = str(Path(__file__).resolve().parents[2] / "conf")


def test_bench_lissajous_run2_exact(benchmark, tmp_path):
    """Wall time of one run; the run itself must finish with status ok (it converges)."""
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        cfg = to_plain(compose("config", overrides=["experiment=lissajous_run2", "controller=agat_exact",
                                                    "progress=false"]))

    def one():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return run(cfg, tmp_path)

    meta = benchmark.pedantic(one, rounds=1, iterations=1)
    assert meta["status"] == "ok"

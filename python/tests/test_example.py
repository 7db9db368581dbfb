"""The example script runs headless and writes its figure."""

import os
import pathlib
import subprocess
import sys

import pytest

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "plot_run.py"


def test_plot_run_writes_a_png(tmp_path, fused_run):
    pytest.importorskip("matplotlib")
    env = dict(os.environ, MPLBACKEND="Agg")
    for extra in ([], ["--run", str(fused_run)]):
        out = tmp_path / f"plot{len(extra)}.png"
        done = subprocess.run([sys.executable, str(EXAMPLE), "--out", str(out), *extra],
                              capture_output=True, text=True, env=env, check=False)
        assert done.returncode == 0, done.stderr
        assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert out.stat().st_size > 20_000
        assert "end error" in done.stdout

"""examples/python/mean_image_matcher.py runs as documented (on a one-second cut of its scenario)."""

import runpy
import sys

from conftest import SOURCE_DIR

EXAMPLE = SOURCE_DIR / "examples" / "python" / "mean_image_matcher.py"


def test_example_prints_both_systems(tmp_path, monkeypatch, capsys):
    text = (SOURCE_DIR / "scenarios" / "ci" / "lab_lights_out_short.yaml").read_text()
    assert "run: {laps: 3}" in text
    short = tmp_path / "lights_out_1s.yaml"
    short.write_text(text.replace("run: {laps: 3}", "run: {duration_s: 1}"))
    monkeypatch.setattr(sys, "argv", [str(EXAMPLE), str(short)])
    runpy.run_path(str(EXAMPLE), run_name="__main__")
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 2
    assert lines[0].startswith("<ratsim.RunResult MeanImageMatcher: 10 frames, precision ")
    assert lines[1].startswith("<ratsim.RunResult ratslam: 10 frames, precision ")

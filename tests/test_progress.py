"""The progress display of ``Scene.run``: a tqdm bar per stage on a terminal when tqdm is
installed, the redrawn line on a terminal without it, a line every few seconds in a log file."""

from __future__ import annotations

import io
import sys

import pytest

from drysusp import scene


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def drive(bar: scene._Progress) -> None:
    bar.relaxing(100, 1000, 1.0)
    bar.relaxing(600, 1000, 2.0)
    bar.note("relaxation: converged after 600 steps")
    bar.update(20e3, 0.01, 500, 1.0)
    bar.update(40e3, 0.02, 1000, 2.0)
    bar.close()


def test_a_bar_per_stage_on_a_terminal_with_tqdm(monkeypatch):
    pytest.importorskip("tqdm")
    out = Terminal()
    monkeypatch.setattr(sys, "stderr", out)
    drive(scene._Progress(True, p_max=100e3))
    text = out.getvalue()
    assert "relaxing:  60%" in text and "600/1000" in text
    assert "relaxation: converged after 600 steps\n" in text
    assert "drying:  40%" in text and "40.00/100 kPa" in text
    assert "water loss 0.0200 kg/m^2, 1000 steps, 500 steps/s" in text
    assert text.endswith("\n")


def test_the_line_on_a_terminal_without_tqdm(monkeypatch):
    monkeypatch.setitem(sys.modules, "tqdm", None)  # import tqdm raises ImportError
    out = Terminal()
    monkeypatch.setattr(sys, "stderr", out)
    drive(scene._Progress(True, p_max=100e3))
    text = out.getvalue()
    assert "\rrelaxing:       600 of at most 1000 steps" in text
    assert "\rp =   40.00 kPa   water loss = 0.0200 kg/m^2" in text
    assert "%|" not in text


def test_lines_every_few_seconds_in_a_log_file(monkeypatch):
    out = io.StringIO()
    monkeypatch.setattr(sys, "stderr", out)
    bar = scene._Progress(True, p_max=100e3)
    bar.relaxing(100, 1000, 1.0)  # under 5 s since the start: not shown
    bar.relaxing(600, 1000, 6.0)
    bar.note("relaxation: converged after 600 steps")  # the drying's timer starts afresh
    bar.update(20e3, 0.01, 500, 2.0)
    bar.update(40e3, 0.02, 1000, 6.0)
    bar.close()
    lines = out.getvalue().splitlines()
    assert len(lines) == 3 and "\r" not in out.getvalue() and "%|" not in out.getvalue()
    assert lines[0].startswith("relaxing:       600 of at most 1000 steps")
    assert lines[1] == "relaxation: converged after 600 steps"
    assert lines[2].startswith("p =   40.00 kPa")


def test_no_output_when_disabled(monkeypatch):
    out = Terminal()
    monkeypatch.setattr(sys, "stderr", out)
    drive(scene._Progress(False, p_max=100e3))
    assert out.getvalue() == ""

"""The paper's figures (flight/figures.py): three PNGs of their sizes, each figure drawn once."""

from __future__ import annotations

import math

import pytest
from PIL import Image

from tagland.flight import figures
from tagland.flight.record import HEADER


class _Telemetry:
    """A 10 s flight at 50 Hz: every column a smooth series; without truth the truth's columns are empty."""

    def __init__(self, truth: bool = True):
        self.truth = truth

    def column(self, name: str) -> list:
        assert name in HEADER, name
        if not self.truth and name in ("n", "e", "d", "rover_n", "rover_e", "deck_down"):
            return [None] * 500
        if name == "t":
            return [0.02 * k for k in range(500)]
        return [-1.0 - math.sin(0.01 * k + len(name)) for k in range(500)]


SUMMARY = {"outcome": "landed", "touchdown_offset_m": 0.12, "seed": 7, "touchdown_time_s": 9.5,
           "first_detection_s": 2.0, "decoys": [{"east": 1.0, "north": 2.0}],
           "faults": [{"fired": True, "at_s": 3.0, "ended_s": 4.0, "kind": "dropout"},
                      {"fired": True, "at_s": 8.0, "ended_s": None, "kind": "freeze"}]}


@pytest.mark.parametrize("truth", [True, False])
def test_three_figures_of_their_sizes(tmp_path, truth):
    paths = figures.write_figures(_Telemetry(truth), tmp_path, SUMMARY if truth else {"outcome": "landed", "seed": 7})
    assert [p.name for p in paths] == ["fig9_plan.png", "fig10_height.png", "fig11_attitude.png"]
    sizes = [Image.open(p).size for p in paths]
    dpi = figures.DPI
    assert sizes == [(6 * dpi, 6 * dpi), (8 * dpi, 4 * dpi), (8 * dpi, 5 * dpi)]


def test_each_figure_is_drawn_once(tmp_path, monkeypatch):
    """The layout runs once and leaves no layout engine behind: savefig would otherwise draw each figure twice."""
    from matplotlib.figure import Figure

    draws = []
    draw = Figure.draw

    def counted(self, renderer):
        draws.append(self)
        return draw(self, renderer)

    monkeypatch.setattr(Figure, "draw", counted)
    figures.write_figures(_Telemetry(), tmp_path, SUMMARY)
    assert len(draws) == 3 and len(set(map(id, draws))) == 3

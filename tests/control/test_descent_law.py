"""Descent law (eq. 11): pixel thresholds vs range thresholds, across the large -> small tag switch."""

import pytest

from tagland.config.pilot import PRESETS
from tagland.control.descent_law import decide
from tagland.control.target import height_of

from ._obs import F, LARGE, SMALL, obs, tag

PAPER, TAGLAND = PRESETS["paper"], PRESETS["tagland"]


def _decide(cfg, det):
    h, _ = height_of(det, obs(0.0, det), cfg)
    return decide(cfg.descent, det.pixel_width, h)


def test_eq_11_on_pixel_width():
    d = PAPER.descent
    assert decide(d, 76.9, None).phase == "far" and decide(d, 76.9, None).rate_m_s == 0.125
    assert decide(d, 77.0, None).phase == "near" and decide(d, 77.0, None).rate_m_s == 0.833
    assert decide(d, 100.0, None).phase == "near"
    assert decide(d, 100.1, None).phase == "final"
    assert decide(d, float("nan"), None).phase == "far"


@pytest.mark.parametrize("h", [8.0, 3.0, 1.5, 1.2, 0.9, 0.6])
def test_both_laws_agree_on_the_large_reference_tag(h):
    det = tag(h, size_m=LARGE)
    assert _decide(PAPER, det).phase == _decide(TAGLAND, det).phase


def test_small_tag_fools_the_pixel_law_not_the_range_law():
    # at 1.2 m the large tag says "near" (Pw = 85.6 px); the small one replacing it gives 25.7 px
    big, small = tag(1.2, size_m=LARGE), tag(1.2, size_m=SMALL)
    assert big.pixel_width == pytest.approx(F * 0.5 / 1.2)
    assert _decide(PAPER, big).phase == "near"
    assert _decide(PAPER, small).phase == "far"  # pixel law: back to the slow rate, as if 4 m up
    assert _decide(TAGLAND, big).phase == _decide(TAGLAND, small).phase == "near"
    # at 0.9 m: the large tag triggers LAND / final; on the small tag the pixel law would wait until 0.31 m
    big, small = tag(0.9, size_m=LARGE), tag(0.9, size_m=SMALL)
    assert _decide(PAPER, big).phase == "final" and _decide(PAPER, small).phase == "far"
    assert _decide(TAGLAND, small).phase == "final"
    assert _decide(PAPER, tag(0.30, size_m=SMALL)).phase == "final"


def test_range_law_falls_back_to_pixels_when_the_tag_size_is_unknown():
    det = tag(1.2, size_m=SMALL, known_size=False)
    assert _decide(TAGLAND, det).phase == "far"


def test_tagland_rates():
    assert _decide(TAGLAND, tag(5.0)).rate_m_s == TAGLAND.descent.slow_rate_m_s == 0.4
    assert _decide(TAGLAND, tag(1.2)).rate_m_s == TAGLAND.descent.fast_rate_m_s

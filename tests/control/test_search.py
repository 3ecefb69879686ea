"""The expanding square: it is laid out in finite time for any centre and altitude (the pilot is a pure core
that must answer every step; a non-finite centre, or one so far out that a leg rounds to nothing, looped forever)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tagland.config.pilot import pilot_config
from tagland.control.search import SearchPattern

ANY = st.floats(allow_nan=True, allow_infinity=True)


@settings(max_examples=60, deadline=None)
@given(st.tuples(ANY, ANY), st.one_of(ANY, st.floats(0.5, 50.0)))
def test_the_square_is_laid_out_for_any_centre_and_altitude(centre, altitude):
    pattern = SearchPattern(pilot_config("deck", None, None))
    pattern.restart(centre)
    pose = SimpleNamespace(position_ned=np.array([0.0, 0.0, -8.0]))
    p = pattern.waypoint(pose, altitude, None, (640, 480))
    assert p.shape == (2,)
    if all(math.isfinite(c) and abs(c) < 1e6 for c in centre) and 0.5 <= altitude <= 10.0:  # footprint < radius
        assert np.all(np.isfinite(p)) and np.linalg.norm(p - np.array(centre)) > 0.0  # a real first leg


def test_a_finite_square_starts_north_of_its_centre():
    pattern = SearchPattern(pilot_config("deck", None, None))
    pattern.restart((10.0, -5.0))
    p = pattern.waypoint(SimpleNamespace(position_ned=np.array([0.0, 0.0, -8.0])), 8.0, None, (640, 480))
    assert p[0] > 10.0 and p[1] == -5.0

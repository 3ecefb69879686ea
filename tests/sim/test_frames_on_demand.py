"""A batch trial renders the detector's frames only as far as its region search reads them
(sim/runner.py `_Frames`): it flies exactly as `tagland sim` flies the same seed, which renders them whole."""

import json

import pytest

from tagland.config.scenario import ScenarioConfig
from tagland.sim import runner
from tagland.sim.runner import simulate
from tagland.sim.world import SimWorld

_CLOCKS = ("wall_time_s", "real_time_factor", "cpu_time_s")  # the only fields that may differ


def _flown(sc, batch: bool, monkeypatch) -> tuple[str, list]:
    """(the summary without its clocks, the extents rendered): as a batch trial, or with whole frames."""
    extents, render_at = [], SimWorld.render_at

    def recorded(self, *a, extent=None, **kw):
        extents.append(extent)
        return render_at(self, *a, extent=extent, **kw)

    monkeypatch.setattr(SimWorld, "render_at", recorded)
    if not batch:  # `tagland sim` renders whole frames for its flight log; here without writing one
        frames = runner._Frames
        monkeypatch.setattr(runner, "_Frames", lambda *a, **kw: frames(*a, **{**kw, "whole": True}))
    summary = simulate(sc, None, video=False)
    monkeypatch.undo()
    return json.dumps({k: v for k, v in summary.items() if k not in _CLOCKS}, sort_keys=True), extents


def _same_flight(sc, monkeypatch) -> None:
    parts, extents = _flown(sc, True, monkeypatch)
    whole, whole_extents = _flown(sc, False, monkeypatch)
    assert parts == whole
    assert set(whole_extents) == {None} and any(e is not None for e in extents)  # parts were rendered


def test_a_batch_trial_flies_as_sim_flies_the_same_seed(monkeypatch):
    _same_flight(ScenarioConfig(seed=0), monkeypatch)


@pytest.mark.slow
@pytest.mark.parametrize("keys", [dict(preset="realistic", seed=1), dict(preset="faults", seed=3),
                                  dict(preset="ship", seed=4), dict(decoy_tags=4, exposure=1.2, image_blur=2, image_noise=3, seed=0)])
def test_a_batch_trial_flies_as_sim_flies_the_same_seed_through_every_imperfection(keys, monkeypatch):
    """noise, blur, exposure, decoys, latency, dropouts, camera faults, a moving deck"""
    _same_flight(ScenarioConfig(**keys, max_duration=40.0), monkeypatch)

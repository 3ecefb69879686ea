"""The vision link: latency spread, frames in order, burst dropouts, camera faults, the stamp contract."""

import numpy as np
import pytest

from tagland.config.faults import FaultSpec
from tagland.config.scenario import ScenarioConfig
from tagland.sim.faults import FaultSchedule
from tagland.sim.vision_link import VisionLink

P = 1.0 / 30.0


def _frames(sc, n=9000, faults=None):
    link = VisionLink(sc, P, FaultSchedule(faults or sc.faults))
    return link, [link.frame(k, k * P) for k in range(n)]


@pytest.mark.parametrize("latency, jitter", [(0.15, 0.02), (0.1, 0.01), (0.2, 0.03)])
def test_latencies_have_the_configured_mean_and_spread_and_stay_in_order(latency, jitter):
    link, fs = _frames(ScenarioConfig(latency=latency, latency_jitter=jitter, seed=4))
    lat = np.array([f.latency for f in fs])
    assert -1e-3 < lat.mean() - latency < 0.25 * jitter  # in order: a late frame holds the next one back
    assert lat.std() == pytest.approx(jitter, rel=0.15)
    stamps = np.array([f.stamp for f in fs])
    assert np.all(np.diff(stamps) >= 0.0)  # in order
    assert np.all(stamps >= np.array([f.capture_t for f in fs]))
    assert link.summary()["latency_std_s"] == pytest.approx(lat.std(), abs=1e-4)


def test_no_latency_no_jitter_is_the_capture_time():
    _, fs = _frames(ScenarioConfig(), n=100)
    assert all(f.stamp == f.capture_t and not f.lost and f.arrives for f in fs)


@pytest.mark.parametrize("dropout, burst", [(0.1, 0.0), (0.1, 0.3), (0.3, 1.0)])
def test_dropout_is_the_fraction_lost_and_bursts_last_as_configured(dropout, burst):
    _, fs = _frames(ScenarioConfig(dropout=dropout, dropout_burst_s=burst, seed=7), n=60000)
    lost = np.array([f.lost for f in fs])
    assert lost.mean() == pytest.approx(dropout, rel=0.15)
    edges = np.flatnonzero(np.diff(np.r_[0, lost.astype(int), 0]))
    runs = (edges[1::2] - edges[::2]) * P
    expected = max(burst, P) if burst > 0 else P / (1 - dropout)  # independent frames: geometric runs
    assert runs.mean() == pytest.approx(expected, rel=0.15)


def test_freeze_repeats_the_last_frame_with_fresh_stamps_and_blackout_delivers_nothing():
    faults = [FaultSpec(kind="camera_freeze", at_s=2.0, duration_s=1.0), FaultSpec(kind="camera_blackout", at_s=5.0, duration_s=0.5)]
    link, fs = _frames(ScenarioConfig(latency=0.05), n=240, faults=faults)
    frozen = [f for f in fs if 2.0 <= f.k * P < 3.0]
    assert frozen and {f.content for f in frozen} == {59} and all(f.capture_t == pytest.approx(59 * P) for f in frozen)
    assert frozen[-1].latency == pytest.approx(3.0 - P - 59 * P + 0.05, abs=P)  # the content ages during the freeze
    dark = [f for f in fs if 5.0 <= f.k * P < 5.5]
    assert dark and not any(f.arrives for f in dark)
    assert all(f.arrives and f.content == f.k for f in fs if f.k * P >= 5.5)
    s = link.summary()
    assert s["frames_blacked_out"] == len(dark) and s["frames_frozen"] == len(frozen)


def test_fault_schedule_fires_at_at_s_for_duration_s():
    sched = FaultSchedule([FaultSpec(kind="gps_glitch", at_s=3.0, duration_s=2.0, magnitude_m=4.0, direction_deg=90),
                           FaultSpec(kind="link_loss", at_s=100.0, duration_s=1.0)])
    for k in range(0, 1000):
        t = k * 0.01
        kinds = sched.update(t)
        assert ("gps_glitch" in kinds) == (3.0 <= t < 5.0 - 1e-9)
        off = sched.gps_offset_ned(t)
        assert off == pytest.approx([0, 4.0, 0] if 3.0 <= t < 5.0 - 1e-9 else [0, 0, 0], abs=1e-9)
    s = sched.summary()
    assert s[0]["fired"] and s[0]["fired_s"] == pytest.approx(3.0) and s[0]["ended_s"] == pytest.approx(5.0)
    assert not s[1]["fired"] and s[1]["fired_s"] is None

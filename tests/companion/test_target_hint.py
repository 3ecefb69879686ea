"""`fly --target-hint URL`: the rover's own MAVLink position reports, in the vehicle's local frame (NED
from its EKF origin, GPS_GLOBAL_ORIGIN), over real loopback UDP from a fake rover."""

from __future__ import annotations

import os
import time

import pytest

from tagland.companion.target_hint import TargetHintSource, parse_hint_url
from tagland.errors import UserError
from tagland.frames import ned_to_geodetic
from tests.companion.fake_vehicle import free_udp_port

os.environ.setdefault("MAVLINK20", "1")
ORIGIN = (47.397742, 8.545594, 488.0)


class FakeRover:
    """The rover's autopilot (or GNSS bridge): sends its position to fly's hint port."""

    def __init__(self, port: int) -> None:
        from pymavlink import mavutil

        self.conn = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=2, dialect="common")

    def global_position(self, n: float, e: float, vn: float, ve: float) -> None:
        lat, lon, alt = ned_to_geodetic(ORIGIN, n, e, 0.0)
        self.conn.mav.global_position_int_send(1000, int(round(lat * 1e7)), int(round(lon * 1e7)), int(alt * 1000), 0,
                                               int(vn * 100), int(ve * 100), 0, 0)

    def follow_target(self, n: float, e: float, vel=None) -> None:
        lat, lon, alt = ned_to_geodetic(ORIGIN, n, e, 0.0)
        caps = 0x1 | (0x2 if vel is not None else 0)
        self.conn.mav.follow_target_send(1000, caps, int(round(lat * 1e7)), int(round(lon * 1e7)), alt,
                                         list(vel or (0.0, 0.0)) + [0.0], [0.0] * 3, [1.0, 0.0, 0.0, 0.0], [0.0] * 3,
                                         [0.0] * 3, 0)

    def close(self) -> None:
        self.conn.close()


def _until(fn, timeout=3.0):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if (v := fn()) is not None:
            return v
        time.sleep(0.01)
    raise AssertionError("nothing arrived")


@pytest.mark.parametrize("bad", ["http://127.0.0.1:5", "udpout://127.0.0.1:14550", "udpin://127.0.0.1:99999",
                                 "udpin://127.0.0.1", "14550", ""])
def test_bad_hint_url_is_one_line(bad):
    with pytest.raises(UserError, match="--target-hint"):
        parse_hint_url(bad)


def test_port_taken_is_one_line():
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        with pytest.raises(UserError, match="cannot listen"):
            TargetHintSource(f"udpin://127.0.0.1:{s.getsockname()[1]}")


def test_rover_reports_become_hints_in_the_local_frame():
    port = free_udp_port()
    t0 = time.monotonic()
    src = TargetHintSource(f"udpin://127.0.0.1:{port}")
    rover = FakeRover(port)
    try:
        rover.global_position(12.0, -7.0, 2.0, 0.5)
        time.sleep(0.3)
        assert src.latest(t0) is None and src.dropped == 1  # no EKF origin yet: not placed, counted
        src.set_origin(*ORIGIN)
        sent = time.monotonic() - t0
        rover.global_position(12.0, -7.0, 2.0, 0.5)
        h = _until(lambda: src.latest(t0))
        assert h.position_ne == pytest.approx((12.0, -7.0), abs=0.02)  # degE7 is ~1 cm
        assert h.velocity_ne == pytest.approx((2.0, 0.5)) and sent <= h.time_s < sent + 0.5  # fly clock, arrival
        rover.follow_target(-3.0, 4.0)
        h = _until(lambda: (x := src.latest(t0)) is not None and x.position_ne[0] < 0 and x or None)
        assert h.position_ne == pytest.approx((-3.0, 4.0), abs=0.02) and h.velocity_ne is None  # no velocity bit
        rover.follow_target(1.0, 1.0, vel=(1.5, -1.0))
        h = _until(lambda: (x := src.latest(t0)) is not None and x.velocity_ne is not None and x or None)
        assert h.velocity_ne == pytest.approx((1.5, -1.0))
        rover.conn.mav.global_position_int_send(1000, 95 * 10**7, 0, 0, 0, 0, 0, 0, 0)  # latitude 95 deg
        time.sleep(0.3)
        assert src.latest(t0).position_ne == pytest.approx((1.0, 1.0), abs=0.02) and src.dropped == 2
    finally:
        rover.close()
        src.close()


def test_bad_hint_url_on_the_command_line_exits_2_before_connecting(capsys):
    from tagland.cli.main import main

    rc = main(["fly", "--connect", f"udpin://127.0.0.1:{free_udp_port()}", "--camera", "0",
               "--target-hint", "udp:/nope"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and err[0].startswith("tagland: error: --target-hint")


class _HintRecorder:
    """The scripted pilot, recording the hint of every observation it is given."""

    def __init__(self, inner) -> None:
        self.inner, self.hints = inner, []

    @property
    def status(self):
        return self.inner.status

    def step(self, obs, t):
        self.hints.append((t, obs.target_hint))
        return self.inner.step(obs, t)


@pytest.mark.slow  # real time, a few seconds
def test_fly_gives_the_pilot_the_rovers_position_in_the_vehicles_local_frame(tmp_path):
    """The vehicle's EKF origin lies 30 m north of where it stands: a rover 5 m east of the vehicle's
    start is at local (-30, 5), and the pilot is given exactly that, stamped on its own clock."""
    import threading

    from tagland.companion.fly import fly
    from tagland.companion.mavsdk_link import FlyError
    from tagland.config.fly import FlyConfig
    from tests.companion.fake_vehicle import ServedFake
    from tests.companion.fly_harness import ScriptedPilot, SyntheticCamera

    port, hint_port = free_udp_port(), free_udp_port()
    pilot = _HintRecorder(ScriptedPilot())
    stop = threading.Event()

    def send() -> None:
        rover = FakeRover(hint_port)
        while not stop.wait(0.1):  # 10 Hz, as a telemetry radio carries it
            rover.global_position(-30.0, 5.0, 1.0, 0.0)
        rover.close()

    sender = threading.Thread(target=send, daemon=True)
    with ServedFake(port, ekf_origin_offset_ned=(30.0, 0.0, 0.0)), SyntheticCamera() as cam:
        sender.start()
        cfg = FlyConfig(connect=f"udpin://127.0.0.1:{port}", camera=cam.url, out=str(tmp_path / "fly"),
                        connect_timeout_s=5.0, max_duration_s=6.0, target_hint=f"udpin://127.0.0.1:{hint_port}")
        try:
            with pytest.raises(FlyError):  # the scripted pilot never lands: max_duration (or, loaded, the watchdog)
                fly(cfg, pilot_factory=lambda c, h: pilot, say=lambda s: None)
        finally:
            stop.set()
            sender.join(timeout=2)
    seen = [(t, h) for t, h in pilot.hints if h is not None]
    assert seen, "the pilot never got a hint"
    t, h = seen[-1]
    assert h.position_ne == pytest.approx((-30.0, 5.0), abs=0.05) and h.velocity_ne == pytest.approx((1.0, 0.0))
    assert 0.0 <= t - h.time_s < 0.5  # stamped at arrival on the fly clock
    import json

    rep = json.loads((tmp_path / "fly" / "summary.json").read_text())["realtime"]["target_hint"]
    assert rep["used"] > 10 and rep["origin"] == pytest.approx([47.397742, 8.545594, 488.0], abs=1e-3)

"""flight.mcap of a simulated flight, read back with the `mcap` reader: channels, schemas, counts,
times that never go backwards, and transforms that match telemetry.csv."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tagland.config.scenario import ScenarioConfig
from tagland.sim.runner import simulate


EXPECTED = {
    "/tf": "foxglove.FrameTransforms",
    "/tf_static": "foxglove.FrameTransforms",
    "/camera/image": "foxglove.CompressedImage",
    "/camera/calibration": "foxglove.CameraCalibration",
    "/camera/annotations": "foxglove.ImageAnnotations",
    "/scene": "foxglove.SceneUpdate",
    "/pilot/status": "tagland.PilotStatus",
    "/autopilot": "tagland.Autopilot",
}


def _read(path):
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        channels = {ch.topic: (summary.schemas[ch.schema_id].name, summary.statistics.channel_message_counts[cid])
                    for cid, ch in summary.channels.items()}
        factory, decoders, messages = DecoderFactory(), {}, []
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            if channel.message_encoding == "json":
                decoded = json.loads(message.data)
            else:
                if schema.id not in decoders:
                    decoders[schema.id] = factory.decoder_for(channel.message_encoding, schema)
                decoded = decoders[schema.id](message.data)
            messages.append((channel.topic, message.log_time, decoded))
    return channels, messages


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    out = tmp_path_factory.mktemp("mcap") / "run"
    summary = simulate(ScenarioConfig(max_duration=14.0), out, video=False)
    return out, summary


@pytest.mark.slow  # a closed-loop flight (14 s simulated)
def test_flight_mcap_channels_counts_and_times(flight):
    out, summary = flight
    channels, messages = _read(out / "flight.mcap")
    assert {topic: schema for topic, (schema, _) in channels.items()} == EXPECTED
    with open(out / "telemetry.csv") as f:
        rows = list(csv.DictReader(f))
    counts = {topic: n for topic, (_, n) in channels.items()}
    assert counts["/tf"] == counts["/autopilot"] == counts["/pilot/status"] == len(rows)
    assert counts["/camera/image"] == counts["/camera/annotations"] > 30  # the pilot's frames at 10 Hz
    assert counts["/camera/calibration"] == counts["/scene"] == counts["/tf_static"] >= math.floor(summary["sim_time_s"])  # 1 Hz
    # the flight's own clock: from 0 to the end of the flight, never backwards on any channel
    last: dict[str, int] = {}
    for topic, t, _ in messages:
        assert t >= last.get(topic, 0), topic
        last[topic] = t
    assert max(last.values()) <= summary["sim_time_s"] * 1e9 + 1


@pytest.mark.slow  # a closed-loop flight (14 s simulated)
def test_flight_mcap_transforms_match_telemetry(flight):
    out, _ = flight
    _, messages = _read(out / "flight.mcap")
    with open(out / "telemetry.csv") as f:
        rows = list(csv.DictReader(f))
    tfs = [m for topic, _, m in messages if topic == "/tf"]
    assert len(tfs) == len(rows)
    for row, msg in list(zip(rows, tfs))[::25]:
        by_child = {tf.child_frame_id: tf for tf in msg.transforms}
        assert set(by_child) == {"vehicle", "deck", "camera"}
        v = by_child["vehicle"].translation
        assert (v.x, v.y, v.z) == pytest.approx((float(row["n"]), float(row["e"]), float(row["d"])), abs=1e-3)
        assert by_child["vehicle"].timestamp.seconds + by_child["vehicle"].timestamp.nanos * 1e-9 == \
            pytest.approx(float(row["t"]), abs=1e-6)
        d = by_child["deck"].translation
        assert (d.x, d.y, d.z) == pytest.approx((float(row["rover_n"]), float(row["rover_e"]),
                                                 float(row["deck_down"])), abs=1e-3)
        q = by_child["deck"].rotation
        yaw = math.degrees(2 * math.atan2(q.z, q.w))  # a rotation about world down only
        assert abs(q.x) < 1e-9 and abs(q.y) < 1e-9
        assert (yaw - float(row["rover_yaw_deg"]) + 180) % 360 - 180 == pytest.approx(0.0, abs=1e-2)
        qv = by_child["vehicle"].rotation
        roll = math.degrees(math.atan2(2 * (qv.w * qv.x + qv.y * qv.z), 1 - 2 * (qv.x ** 2 + qv.y ** 2)))
        assert roll == pytest.approx(float(row["roll_deg"]), abs=1e-2)


@pytest.mark.slow  # a closed-loop flight (14 s simulated)
def test_camera_points_down_and_images_decode(flight):
    import cv2

    out, _ = flight
    _, messages = _read(out / "flight.mcap")
    tf = next(m for topic, _, m in messages if topic == "/tf")
    cam = {t.child_frame_id: t for t in tf.transforms}["camera"].rotation
    # the camera's z (out of the lens) in the vehicle frame: down (FRD z) while the vehicle is level
    x, y, z, w = cam.x, cam.y, cam.z, cam.w
    z_axis = np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])
    assert z_axis == pytest.approx([0, 0, 1], abs=0.05)
    img = next(m for topic, _, m in messages if topic == "/camera/image")
    gray = cv2.imdecode(np.frombuffer(img.data, np.uint8), cv2.IMREAD_GRAYSCALE)
    assert img.format == "jpeg" and gray.shape == (480, 640)
    ann = next(m for topic, _, m in messages if topic == "/camera/annotations")
    assert len(ann.points) >= 1 and len(ann.points[0].points) == 40  # the 11x11 grid's 20 lines
    cal = next(m for topic, _, m in messages if topic == "/camera/calibration")
    assert (cal.width, cal.height) == (640, 480) and cal.K[0] == pytest.approx(205.46, abs=0.01)


def test_live_log_serves_on_loopback(tmp_path):
    """`--foxglove`: the same channels on Foxglove's WebSocket server, here on an ephemeral loopback port."""
    import socket

    from tagland.flight.flight_log import FlightLog
    from tagland.vision.board import default_board
    from tagland.vision.camera import default_camera

    log = FlightLog(tmp_path / "f.mcap", default_camera(), default_board(), live=True, live_port=0)
    try:
        port = log.live_port
        assert port and port > 0
        with socket.create_connection(("127.0.0.1", port), timeout=2.0) as s:
            s.sendall(b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                      b"Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
                      b"Sec-WebSocket-Protocol: foxglove.sdk.v1\r\n\r\n")
            assert s.recv(64).startswith(b"HTTP/1.1 101")
    finally:
        log.close()
    assert (tmp_path / "f.mcap").stat().st_size > 0


def test_close_stops_the_live_server_before_it_finishes_the_file(tmp_path):
    """The order that keeps a viewer connecting at the end from deadlocking the process: the writer's
    close holds the GIL while it waits for the SDK context's lock, which the server's thread holds while
    it registers the new client and waits for the GIL to log (3 hangs in 70 fresh processes before)."""
    from tagland.flight.flight_log import FlightLog
    from tagland.vision.board import default_board
    from tagland.vision.camera import default_camera

    log = FlightLog(tmp_path / "f.mcap", default_camera(), default_board(), live=True, live_port=0)
    calls = []
    server, writer = log._server, log._writer

    class Spy:
        def __init__(self, name, inner):
            self.name, self.inner = name, inner

        def stop(self):
            calls.append(self.name)
            self.inner.stop()

        def close(self):
            calls.append(self.name)
            self.inner.close()
    log._server, log._writer = Spy("server", server), Spy("writer", writer)
    log.close()
    assert calls == ["server", "writer"]
    assert (tmp_path / "f.mcap").stat().st_size > 0
    log.close()  # twice: nothing left to stop or finish
    assert calls == ["server", "writer"]


def _json_fields_seen(path) -> dict[str, set]:
    """Each JSON channel's fields sent, asserting one type a schema field and every value of that type."""
    from mcap.reader import make_reader

    kinds = {"string": str, "integer": int, "number": (int, float), "boolean": bool}
    seen: dict[str, set] = {}
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            if channel.message_encoding != "json":
                continue
            props = json.loads(schema.data)["properties"]
            assert all(isinstance(p["type"], str) for p in props.values()), channel.topic
            for key, value in json.loads(message.data).items():
                expected = kinds[props[key]["type"]]
                assert isinstance(value, expected) and not (expected is int and isinstance(value, bool)), (key, value)
                seen.setdefault(channel.topic, set()).add(key)
    return seen


@pytest.mark.slow  # two closed-loop flights (14 s simulated each)
def test_json_channels_one_type_a_field(flight, tmp_path):
    """Foxglove's JSON-schema reader takes one type per field (a union such as ["number", "null"]
    drops the channel): every schema field has one type, and every value sent is of that type. The
    default (deck) pilot selects no matrix cell, so the matrix law flies too, for the cell's fields."""
    out, _ = flight
    seen = _json_fields_seen(out / "flight.mcap")
    assert {"state", "height_estimate_m"} <= seen["/pilot/status"]
    assert {"mode", "armed", "sp_thrust"} <= seen["/autopilot"]
    simulate(ScenarioConfig(max_duration=14.0, controller="tagland"), tmp_path / "matrix", video=False)
    matrix = _json_fields_seen(tmp_path / "matrix" / "flight.mcap")
    assert {"state", "height_estimate_m", "cell_i"} <= matrix["/pilot/status"]


@settings(max_examples=200, deadline=None)
@given(st.floats(-1.5, 1.5), st.floats(-1.5, 1.5), st.floats(-math.pi, math.pi))
def test_camera_transform_in_plain_floats_is_the_matrix_product(roll, pitch, yaw):
    """The record's vehicle -> camera rotation, in plain floats, is R_wv.T @ nadir_camera_rotation(heading) to
    the last bit or so (numpy's product may fuse a multiply-add)."""
    from tagland.flight.foxglove_messages import _vehicle_from_camera
    from tagland.frames import euler_to_R, nadir_camera_rotation

    R = euler_to_R(roll, pitch, yaw)
    expected = R.T @ nadir_camera_rotation(math.atan2(R[1, 0], R[0, 0]))
    assert np.abs(np.array(_vehicle_from_camera(R.tolist())) - expected).max() <= 4e-16

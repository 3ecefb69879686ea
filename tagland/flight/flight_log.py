"""`flight.mcap`: the flight as Foxglove opens it, written with the Foxglove SDK; optionally live.

A `FlightLog` is a sink of the one record step (`Telemetry(also=[log])`: every `StepRecord` of
every path goes through `record`) plus the camera frames the path hands it (`frame`). Channels
(schemas are Foxglove's own; JSON channels carry a JSON schema):

| topic | schema | what |
|---|---|---|
| `/tf` | foxglove.FrameTransforms | world -> vehicle, world -> deck, vehicle -> camera, every record |
| `/tf_static` | foxglove.FrameTransforms | map -> world (ENU -> NED), 1 Hz |
| `/camera/image` | foxglove.CompressedImage | JPEG of every frame the pilot used (and every video frame when video is on) |
| `/camera/calibration` | foxglove.CameraCalibration | the camera model, 1 Hz |
| `/camera/annotations` | foxglove.ImageAnnotations | tag outlines and ids, the 11x11 grid, the selected cell |
| `/scene` | foxglove.SceneUpdate | the board and the rover in the deck frame, 1 Hz |
| `/pilot/status` | JSON | state, cell, commands, Pw, height estimate, tracked tag, descent rate |
| `/autopilot` | JSON | mode, armed, landed, the setpoint |

Log times are the flight's own clock (simulated seconds, or seconds since the flight started in
`fly`) as nanoseconds, so a flight opens at t = 0 in Foxglove. `live=True` also serves every
channel on Foxglove's WebSocket protocol (`foxglove.start_server`, loopback by default).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from tagland.flight import foxglove_messages as fm
from tagland.flight.record import setpoint_kind
from tagland.types import AttitudeSetpoint

JPEG_QUALITY = 60  # measured: the default run's video frames at 60 keep flight.mcap near 20 MB
SLOW_PERIOD_S = 1.0  # the fixed map frame, calibration and scene, for a viewer that joins late

# One type a field: Foxglove's JSON-schema reader refuses unions such as ["number", "null"] (the
# channel is then dropped), so a value that is unknown this instant is left out of the message.
PILOT_SCHEMA = {
    "type": "object", "title": "tagland.PilotStatus",
    "properties": {
        "state": {"type": "string"}, "cell_i": {"type": "integer"}, "cell_j": {"type": "integer"},
        "command_pitch_deg": {"type": "number"}, "command_roll_deg": {"type": "number"},
        "pixel_width": {"type": "number"}, "height_estimate_m": {"type": "number"},
        "tracked_tag_id": {"type": "integer"}, "descent_rate_m_s": {"type": "number"},
        "detections": {"type": "integer"},
    },
}
AUTOPILOT_SCHEMA = {
    "type": "object", "title": "tagland.Autopilot",
    "properties": {
        "mode": {"type": "string"}, "armed": {"type": "boolean"},
        "landed": {"type": "boolean"}, "setpoint": {"type": "string"},
        "sp_roll_deg": {"type": "number"}, "sp_pitch_deg": {"type": "number"},
        "sp_yaw_deg": {"type": "number"}, "sp_thrust": {"type": "number"},
    },
}


def _ns(t: float) -> int:
    return max(0, int(round(float(t) * 1e9)))


def _known(fields: dict) -> dict:
    return {k: v for k, v in fields.items() if v is not None}


def _num(x):
    return None if x is None or not math.isfinite(x) else float(x)


def _json(fields: dict) -> bytes:
    return json.dumps(_known(fields)).encode("utf-8")  # what foxglove.Channel.log does with a dict


def _pilot_fields(st, obs) -> dict:
    return {
        "state": st.state.value if hasattr(st.state, "value") else str(st.state),
        "cell_i": None if st.cell is None else int(st.cell[0]), "cell_j": None if st.cell is None else int(st.cell[1]),
        "command_pitch_deg": _num(st.command_pitch_deg), "command_roll_deg": _num(st.command_roll_deg),
        "pixel_width": _num(st.pixel_width), "height_estimate_m": _num(st.height_estimate_m),
        "tracked_tag_id": st.tracked_tag_id, "descent_rate_m_s": _num(st.descent_rate_m_s),
        "detections": None if obs is None else len(obs.detections),
    }


def _autopilot_fields(v, sp) -> dict:
    att = sp if isinstance(sp, AttitudeSetpoint) else None
    return {
        "mode": None if v is None else v.mode.value, "armed": None if v is None else bool(v.armed),
        "landed": None if v is None else bool(v.landed), "setpoint": setpoint_kind(sp),
        "sp_roll_deg": None if att is None else float(np.degrees(att.roll)),
        "sp_pitch_deg": None if att is None else float(np.degrees(att.pitch)),
        "sp_yaw_deg": None if att is None else float(np.degrees(att.yaw)),
        "sp_thrust": None if att is None else float(att.thrust),
    }


class FlightLog:
    def __init__(self, path: Path | str | None, camera, board, *, camera_offset_frd=(0.0, 0.0, 0.0),
                 live: bool = False, live_host: str = "127.0.0.1", live_port: int = 8765,
                 jpeg_quality: int = JPEG_QUALITY) -> None:
        import foxglove
        from foxglove.channels import (CameraCalibrationChannel, CompressedImageChannel, FrameTransformsChannel,
                                       ImageAnnotationsChannel, SceneUpdateChannel)

        self.camera, self.board = camera, board
        self.camera_offset_frd = tuple(np.asarray(camera_offset_frd, dtype=np.float64).tolist())  # plain floats (record's)
        self.jpeg_quality = jpeg_quality
        self.ctx = foxglove.Context()  # this flight's own channels and sinks (a batch runs many flights)
        self._writer = foxglove.open_mcap(str(path), context=self.ctx) if path is not None else None
        self._server = None
        if live:
            try:
                self._server = foxglove.start_server(name="tagland", host=live_host, port=live_port, context=self.ctx)
            except Exception as exc:  # noqa: BLE001 -- the SDK raises its own errors for a port in use
                from tagland.errors import UserError

                self.close()
                raise UserError(f"--foxglove {live_host}:{live_port}: cannot serve ({exc})") from None
        c = self.ctx
        self.tf = FrameTransformsChannel("/tf", context=c)
        self.tf_static = FrameTransformsChannel("/tf_static", context=c)
        self.image = CompressedImageChannel("/camera/image", context=c)
        self.calibration = CameraCalibrationChannel("/camera/calibration", context=c)
        self.annotations = ImageAnnotationsChannel("/camera/annotations", context=c)
        self.scene = SceneUpdateChannel("/scene", context=c)
        self.pilot = foxglove.Channel("/pilot/status", schema=PILOT_SCHEMA, context=c)
        self.autopilot = foxglove.Channel("/autopilot", schema=AUTOPILOT_SCHEMA, context=c)
        self._slow_t: float | None = None
        self._pilot_json = self._autopilot_json = None  # (what it encodes, ..., the JSON bytes)
        self.frames = 0

    @classmethod
    def for_sim_world(cls, world, path: Path | None, live: bool = False) -> "FlightLog":
        """The log of a simulated flight: the world's camera, board and camera mount (renderer built)."""
        if getattr(world, "camera", None) is None:
            world.build_renderer()  # camera, board
        cam_pos, _ = world.camera_pose()
        tr = world.truth()
        offset = np.asarray(tr.R_ned_frd).T @ (np.asarray(cam_pos) - np.asarray(tr.pos_ned))  # body FRD
        return cls(path, world.camera, world.board, camera_offset_frd=offset, live=live)

    @property
    def live_port(self) -> int | None:
        return None if self._server is None else self._server.port

    # ---- the record step ---------------------------------------------------------------------

    def record(self, rec) -> None:
        """One StepRecord: transforms, the pilot's status, the autopilot's mode and setpoint.

        Every record logs one message on each channel. The pilot's status and the setpoint change
        at the pilot's rate, not the telemetry's: their JSON is encoded once per change (status,
        observation and setpoint are immutable, so they are compared by identity)."""
        t, ns = rec.t, _ns(rec.t)
        self._slow(t)
        transforms = fm.flight_transforms(rec, self.camera_offset_frd)
        self.tf.log(fm.messages().FrameTransforms(transforms=transforms), log_time=ns)
        st, obs = rec.status, rec.observation
        if st is not None:
            if self._pilot_json is None or self._pilot_json[0] is not st or self._pilot_json[1] is not obs:
                self._pilot_json = (st, obs, _json(_pilot_fields(st, obs)))
            self.pilot.log(self._pilot_json[2], log_time=ns)
        v, sp = rec.vehicle, rec.setpoint
        if v is not None or sp is not None:
            key = None if v is None else (v.mode, v.armed, v.landed)
            if self._autopilot_json is None or self._autopilot_json[0] != key or self._autopilot_json[1] is not sp:
                self._autopilot_json = (key, sp, _json(_autopilot_fields(v, sp)))
            self.autopilot.log(self._autopilot_json[2], log_time=ns)

    def frame(self, t: float, gray: np.ndarray, detections=None, cell=None) -> None:
        """One camera frame at its capture time `t`, with the tags found in it and the pilot's cell."""
        ns = _ns(t)
        self._slow(t)
        self.image.log(fm.compressed_image(t, gray, self.jpeg_quality), log_time=ns)
        h, w = gray.shape[:2]
        self.annotations.log(fm.image_annotations(t, detections, cell, w, h), log_time=ns)
        self.frames += 1

    def _slow(self, t: float) -> None:
        if self._slow_t is not None and t - self._slow_t < SLOW_PERIOD_S and t >= self._slow_t:
            return
        self._slow_t = t
        ns = _ns(t)
        self.tf_static.log(fm.messages().FrameTransforms(transforms=fm.static_transforms(t)), log_time=ns)
        self.calibration.log(fm.camera_calibration(t, self.camera), log_time=ns)
        self.scene.log(fm.scene(t, self.board), log_time=ns)

    def close(self) -> None:
        """Stop the live server, then finish the file. The SDK reports a failed write, such as a full
        disk, as its own RuntimeError when the file is finished: raised here as the OSError it is.

        The server goes first: a viewer connecting while the file is finished deadlocked the process
        (3 in 70 fresh runs; a clean-clone CI hung in tests/sim/test_flight_mcap.py). The writer's
        close holds the GIL while it waits for the context's lock, and the SDK's thread that registers
        the new client holds that lock while its log call (pyo3-log) waits for the GIL. Stopped first,
        the server has no client left mid-registration (0 in 100 runs)."""
        writer, self._writer = self._writer, None
        server, self._server = self._server, None
        try:
            if server is not None:
                server.stop()
        finally:
            try:
                if writer is not None:
                    writer.close()
            except RuntimeError as exc:
                raise OSError(f"flight.mcap: {exc}") from None

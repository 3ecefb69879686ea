"""What PX4 tells `tagland fly` besides telemetry: STATUSTEXT (logged; the last failure goes into
refusals' error lines), RC presence (a mode PX4 enters by itself counts as a human's choice only with
RC), and ATTITUDE_TARGET's thrust (what PX4 really commands to hover: MPC_THR_HOVER is a static
parameter, PX4's hover-thrust estimate is never written back to it).

The hover thrust is the vertical part of ATTITUDE_TARGET's thrust while PX4's own position control
holds a steady vertical speed (HOLD, or the TAKEOFF climb at its constant MPC_TKO_SPEED: at zero
vertical acceleration thrust balances weight, the same relation PX4's mc_hover_thrust_estimator
fits), averaged over the latest HOVER_WINDOW_S of such samples."""

from __future__ import annotations

import asyncio
import math
import time

from collections.abc import Callable

from tagland.types import FlightMode, VehicleState

HOVER_WINDOW_S = 1.0  # ATTITUDE_TARGET thrust averaged over this much steady vertical speed
STEADY_ACCEL_M_S2 = 0.5  # |vertical acceleration| below this counts as steady
STEADY_XY_M_S = 0.5


class Px4Feedback:
    def __init__(self, system, vehicle: Callable[[], VehicleState], events: list) -> None:
        """vehicle: the link's latest telemetry; events: its log."""
        self.system, self._vehicle, self._events = system, vehicle, events
        self.statustexts: list[tuple[float, str, str]] = []  # (monotonic, severity name, text)
        self.rc_available = False
        self._thrust_in_hold: list[tuple[float, float]] = []  # (monotonic, vertical thrust) while steady
        self._last_vz: tuple[float, float] | None = None  # (monotonic, vz) at the previous ATTITUDE_TARGET

    def on_rc_status(self, rc) -> None:
        self.rc_available = bool(rc.is_available)

    def on_statustext(self, st) -> None:
        now = time.monotonic()
        sev = getattr(st.type, "name", str(st.type)).lower()
        self.statustexts.append((now, sev, st.text))
        del self.statustexts[:-200]
        self._events.append((now, f"PX4 {sev}: {st.text}"))

    def last_failure(self, since: float = 0.0) -> str | None:
        """The latest PX4 STATUSTEXT of severity error or worse (e.g. "Preflight Fail: ..."), if any."""
        bad = ("emergency", "alert", "critical", "error")
        texts = [text for t, sev, text in self.statustexts if t >= since and sev in bad]
        return texts[-1] if texts else None

    async def watch_attitude_target(self) -> None:
        """ATTITUDE_TARGET.thrust at steady vertical speed in HOLD / TAKEOFF: the hover thrust PX4 commands."""
        import json

        from mavsdk.asyncio.plugins.mavlink_direct import MavlinkDirectAsync

        try:
            async for msg in MavlinkDirectAsync(self.system).subscribe_message("ATTITUDE_TARGET"):
                v, now = self._vehicle(), time.monotonic()
                if v.velocity_ned is None:
                    continue
                vn, ve, vd = v.velocity_ned
                last, self._last_vz = self._last_vz, (now, vd)
                if last is None or not 0.02 < now - last[0] < 0.5:
                    continue
                steady = abs(vd - last[1]) / (now - last[0]) < STEADY_ACCEL_M_S2 and math.hypot(vn, ve) < STEADY_XY_M_S
                if v.mode in (FlightMode.HOLD, FlightMode.TAKEOFF) and steady and v.armed and not v.landed:
                    thrust = float(json.loads(msg.fields_json).get("thrust", math.nan))
                    if math.isfinite(thrust) and 0.0 < thrust < 1.0:
                        self._thrust_in_hold.append((now, thrust * math.cos(v.roll or 0.0) * math.cos(v.pitch or 0.0)))
                        del self._thrust_in_hold[:-500]
        except asyncio.CancelledError:
            raise
        except Exception as exc:  # noqa: BLE001 (no MavlinkDirect message support: MPC_THR_HOVER stays)
            self._events.append((time.monotonic(), f"no ATTITUDE_TARGET ({exc.__class__.__name__})"))

    def hover_from_hold(self) -> float | None:
        """Mean vertical ATTITUDE_TARGET thrust over the latest HOVER_WINDOW_S of steady samples (None
        until there are that many, at PX4's 10 Hz stream)."""
        pts = self._thrust_in_hold
        if len(pts) < 5 or pts[-1][0] - pts[0][0] < HOVER_WINDOW_S:
            return None
        recent = [th for t, th in pts if t >= pts[-1][0] - HOVER_WINDOW_S]
        return sum(recent) / len(recent)

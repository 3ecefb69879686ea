"""After the pilot's touchdown: make sure PX4 ends up landed and disarmed, never armed on a moving deck.

The pilot's TOUCHDOWN commands level attitude at its minimum thrust (from the vehicle's
MPC_MANTHR_MIN, so PX4's detector accepts it in OFFBOARD) and waits for the autopilot to report
landed. PX4's own chain (src/modules/land_detector/MulticopterLandDetector.cpp, commander's
auto-disarm after COM_DISARM_LAND) then disarms. This guard covers the cases where it will not:

- landed but still armed COM_DISARM_LAND + `disarm_margin_s` later: disarm by command (PX4
  accepts a disarm when landed, `Commander::disarm`);
- not landed, and the vehicle moves faster than LNDMC_XY_VEL_MAX with the deck: PX4 never sees
  ground contact there (`_get_ground_contact_state`: horizontal movement). Once the gear has been
  in contact for `contact_s` (vertical speed within LNDMC_Z_VEL_MAX, level within `max_tilt_deg`,
  every step of that window), force-disarm (MAV_CMD_COMPONENT_ARM_DISARM with 21196), the evidence
  in the reason;
- not landed on a slow deck `land_after_s` after contact: hand over to PX4 LAND, whose detector runs
  with climb-rate control; still not landed `force_after_land_s` later: force-disarm, with evidence.
  Only a deck slower than `land_max_speed` is handed to LAND: LAND holds the vehicle's position over
  the ground, so on a deck still moving (1.3-1.5 m/s, a car in `city`) it dragged the vehicle against
  the deck's motion until the body hit it; a deck that moves gets the force-disarm instead.

Pure and synchronous: `update(t, pilot_state, vehicle)` -> an action or None; no I/O.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from tagland.frames import tilt_deg
from tagland.types import PilotState, VehicleState


@dataclass(frozen=True)
class GuardLimits:
    xy_vel_max: float = 1.5  # LNDMC_XY_VEL_MAX, read from the vehicle
    z_vel_max: float = 0.25  # LNDMC_Z_VEL_MAX
    disarm_land_s: float = 2.0  # COM_DISARM_LAND
    trig_time_s: float = 1.0  # LNDMC_TRIG_TIME
    contact_s: float = 1.0  # gear in contact this long before a forced disarm
    max_tilt_deg: float = 15.0
    disarm_margin_s: float = 2.0
    land_after_s: float = 3.0  # > LNDMC_TRIG_TIME: PX4 had its chance in OFFBOARD
    land_max_speed: float = 0.5  # m/s: a deck moving faster than this is not handed to LAND (it holds position)
    force_after_land_s: float = 6.0

    @classmethod
    def from_px4(cls, get: Callable[[str, float], float]) -> "GuardLimits":
        """From the vehicle's PX4 parameters; `get(name, default)` (fly: read at connect; the simulator: its own)."""
        return cls(xy_vel_max=get("LNDMC_XY_VEL_MAX", 1.5), z_vel_max=get("LNDMC_Z_VEL_MAX", 0.25),
                   disarm_land_s=get("COM_DISARM_LAND", 2.0), trig_time_s=get("LNDMC_TRIG_TIME", 1.0))


@dataclass(frozen=True)
class GuardAction:
    kind: str  # "land" | "disarm" | "force_disarm"
    reason: str


class TouchdownGuard:
    def __init__(self, limits: GuardLimits | None = None) -> None:
        self.lim = limits or GuardLimits()
        self.contact_since: float | None = None
        self.landed_since: float | None = None
        self.land_since: float | None = None
        self._max_vz = self._max_tilt = self._min_speed = self._max_speed = 0.0
        self.actions: list[tuple[float, GuardAction]] = []

    def update(self, t: float, pilot_state: str, v: VehicleState) -> GuardAction | None:
        if not v.armed or pilot_state not in (PilotState.TOUCHDOWN, PilotState.LANDED):
            self.contact_since = self.landed_since = None
            return None
        lim = self.lim
        if v.landed:
            self.landed_since = t if self.landed_since is None else self.landed_since
            if t - self.landed_since >= lim.disarm_land_s + lim.disarm_margin_s:
                return self._act(t, "disarm", f"PX4 reports landed for {t - self.landed_since:.1f} s but is still "
                                              f"armed (COM_DISARM_LAND {lim.disarm_land_s:g} s): disarm")
            return None
        self.landed_since = None
        vn, ve, vd = v.velocity_ned
        tilt = tilt_deg(v.roll, v.pitch)
        speed = math.hypot(vn, ve)
        if abs(vd) > lim.z_vel_max or tilt > lim.max_tilt_deg:  # not (yet) resting on the gear
            self.contact_since = None
            return None
        if self.contact_since is None:
            self.contact_since, self._max_vz, self._max_tilt = t, 0.0, 0.0
            self._min_speed, self._max_speed = math.inf, 0.0
        self._max_vz, self._max_tilt = max(self._max_vz, abs(vd)), max(self._max_tilt, tilt)
        self._min_speed, self._max_speed = min(self._min_speed, speed), max(self._max_speed, speed)
        held = t - self.contact_since
        evidence = (f"gear in contact {held:.1f} s (|vz| <= {self._max_vz:.2f} m/s, tilt <= {self._max_tilt:.1f} deg, "
                    f"ground speed >= {self._min_speed:.2f} m/s)")
        if self._min_speed > lim.xy_vel_max and held >= lim.contact_s:
            return self._act(t, "force_disarm", f"{evidence}: above LNDMC_XY_VEL_MAX {lim.xy_vel_max:g} m/s PX4 "
                                                "never detects landing; force-disarmed")
        # slow throughout, not only at some moment: a car that set off from a stop under the vehicle (0.15 -> 3 m/s,
        # `city`, tuning) was handed to LAND, which held the vehicle against it until it slid off the deck
        if self.land_since is None and held >= lim.land_after_s and self._max_speed > lim.land_max_speed:
            return self._act(t, "force_disarm", f"{evidence}, PX4 not landed after {held:.1f} s on a deck moving "
                                                f"faster than {lim.land_max_speed:g} m/s (up to {self._max_speed:.2f}; "
                                                "LAND would hold position against it): force-disarmed")
        if self.land_since is None and held >= lim.land_after_s:
            self.land_since = t
            return self._act(t, "land", f"{evidence}, PX4 not landed after {held:.1f} s: hand over to LAND")
        if self.land_since is not None:
            if t - self.land_since >= lim.force_after_land_s:
                return self._act(t, "force_disarm", f"{evidence}; LAND for {t - self.land_since:.1f} s without PX4 "
                                                    "detecting landing: force-disarmed")
            return GuardAction("land", "handed over to LAND")
        return None

    def _act(self, t: float, kind: str, reason: str) -> GuardAction:
        a = GuardAction(kind, reason)
        if not self.actions or self.actions[-1][1] != a:
            self.actions.append((t, a))
        return a

"""The served vehicle's local frame, as PX4 defines it: NED from the EKF origin, not from home.

PX4 (v1.14-v1.16, main):
- EKF2 sets its origin once, at the first good GPS fix after power-on (`Ekf::setEkfGlobalOrigin`
  / `_pos_ref.initReference`, src/modules/ekf2/EKF/); `vehicle_local_position` x, y, z are NED
  metres from it, and its `ref_lat`, `ref_lon`, `ref_alt` are the origin's geodetic position.
  LOCAL_POSITION_NED carries x, y, z (src/modules/mavlink/streams/LOCAL_POSITION_NED.hpp);
  GPS_GLOBAL_ORIGIN carries ref_lat/lon/alt, sent when it changes or is asked for
  (streams/GPS_GLOBAL_ORIGIN.hpp, `request_message`).
- Home is another point: commander sets it automatically while disarmed and landed (first valid
  position, then whenever the vehicle has moved) and once more at arming
  (src/modules/commander/HomePosition.cpp, `HomePosition::update` / `setHomePosition`). Its
  x, y, z are in the local frame (`ref_pos.project(lat, lon, home.x, home.y)`,
  `home.z = -(alt - ref_alt)`); HOME_POSITION carries both (streams/HOME_POSITION.hpp).
- GLOBAL_POSITION_INT's `relative_alt` is the altitude above home (streams/GLOBAL_POSITION_INT.hpp:
  `(gpos.alt - home.alt) * 1000`).

So a vehicle powered on in one place and armed in another reports a local position that is not
zero at take-off, and `tagland fly` must only use relative geometry in it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from tagland.frames import ned_to_geodetic

@dataclass
class LocalFrame:
    """The EKF origin (geodetic, and where it lies in the world NED the simulator uses) and home."""

    origin_geodetic: tuple[float, float, float]  # ref_lat deg, ref_lon deg, ref_alt AMSL m
    origin_world_ned: tuple[float, float, float]  # the same point in the caller's world NED, m
    home_local: tuple[float, float, float] | None = field(default=None)  # home x, y, z (NED from the origin)
    _was_armed: bool = False

    def local(self, world_ned) -> tuple[float, float, float]:
        """World NED -> local NED (from the EKF origin)."""
        return tuple(float(w - o) for w, o in zip(world_ned, self.origin_world_ned))

    def geodetic(self, local_ned) -> tuple[float, float, float]:
        return ned_to_geodetic(self.origin_geodetic, *local_ned)

    def track_home(self, armed: bool, landed: bool, local_ned) -> None:
        """HomePosition::update: follow the vehicle while disarmed on the ground; set once at arming."""
        if (not armed and landed) or self.home_local is None or (armed and not self._was_armed):
            self.home_local = tuple(float(v) for v in local_ned)
        self._was_armed = armed

    @property
    def home(self) -> tuple[float, float, float]:
        return self.home_local if self.home_local is not None else (0.0, 0.0, 0.0)

    def home_geodetic(self) -> tuple[float, float, float]:
        return self.geodetic(self.home)

    def relative_alt(self, local_d: float) -> float:
        """Height above home (GLOBAL_POSITION_INT relative_alt, m)."""
        return self.home[2] - local_d

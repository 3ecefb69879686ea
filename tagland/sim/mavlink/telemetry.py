"""The vehicle's outgoing MAVLink streams, as PX4 sends them (units and frames per common.xml)."""

from __future__ import annotations

import math

from tagland.sim.mavlink import px4_modes
from tagland.sim.mavlink.link import Link
from tagland.sim.mavlink.local_frame import LocalFrame
from tagland.types import FlightMode, VehicleState

LANDED_ON_GROUND, LANDED_IN_AIR, LANDED_TAKEOFF, LANDED_LANDING = 1, 2, 3, 4
# SYS_STATUS sensors (MAV_SYS_STATUS_SENSOR) the simulated vehicle has: an IMU (3D gyro, 3D accel),
# a position estimate (reported as GPS), the attitude estimate (AHRS), the control loops (angular
# rate, attitude, yaw, altitude, position) and the motor outputs. No magnetometer, barometer,
# battery, RC or fence: those are not claimed. The geofence bit is healthy (not present, never
# breached): ground stations read its health alone and announce "fence breach" when it is clear.
SENSORS_PRESENT = 0x1 | 0x2 | 0x20 | 0x400 | 0x800 | 0x1000 | 0x2000 | 0x4000 | 0x8000 | 0x200000
GEOFENCE = 0x100000
SENSORS_HEALTH = SENSORS_PRESENT | GEOFENCE


def landed_state(vs: VehicleState) -> int:
    if not vs.armed or vs.landed:
        return LANDED_ON_GROUND
    if vs.mode == FlightMode.TAKEOFF:
        return LANDED_TAKEOFF
    if vs.mode == FlightMode.LAND:
        return LANDED_LANDING
    return LANDED_IN_AIR


def send_home(link: Link, t: float, frame: LocalFrame) -> None:
    """HOME_POSITION: home's geodetic position and its x, y, z in the local frame (streams/HOME_POSITION.hpp)."""
    lat, lon, alt = frame.home_geodetic()
    x, y, z = frame.home
    link.mav.home_position_send(
        int(lat * 1e7), int(lon * 1e7), int(alt * 1000), x, y, z, [1.0, 0.0, 0.0, 0.0], 0.0, 0.0, 0.0,
        int(t * 1e6),
    )


def send_global_origin(link: Link, t: float, frame: LocalFrame) -> None:
    """GPS_GLOBAL_ORIGIN: the EKF origin (vehicle_local_position ref_lat/lon/alt, streams/GPS_GLOBAL_ORIGIN.hpp)."""
    lat, lon, alt = frame.origin_geodetic
    link.mav.gps_global_origin_send(int(lat * 1e7), int(lon * 1e7), int(alt * 1000), int(t * 1e6))


def send_autopilot_version(link: Link) -> None:
    # capabilities: MAVLINK2 | SET_ATTITUDE_TARGET | COMMAND_INT | PARAM_FLOAT | SET_POSITION_TARGET_LOCAL_NED
    caps = 0x2000 | 0x40 | 0x8 | 0x2 | 0x80
    version = (1 << 24) | (15 << 16) | (0 << 8) | 255  # reports "PX4 1.15.0 release" (simulated)
    link.mav.autopilot_version_send(caps, version, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0, 0, 1)


def publish_streams(link: Link, t: float, vs: VehicleState, kin: VehicleState, frame: LocalFrame) -> None:
    """Send every stream of `link` that is due at vehicle time t: the mode and arming of `vs`, the
    position (local NED, from the EKF origin: `frame`), velocity, attitude and body rates of `kin`."""
    mav = link.mav
    boot_ms = int(t * 1000) & 0xFFFFFFFF
    n, e, d = kin.position_ned
    vn, ve, vd = kin.velocity_ned
    if link.due("HEARTBEAT", t):
        status = 4 if vs.armed else 3  # MAV_STATE_ACTIVE / MAV_STATE_STANDBY
        mav.heartbeat_send(
            13, 12, px4_modes.base_mode(vs.mode, vs.armed), px4_modes.encode_custom_mode(vs.mode), status
        )  # MAV_TYPE_HEXAROTOR, MAV_AUTOPILOT_PX4
    if link.due("SYS_STATUS", t):
        # load 20 %; no battery: voltage UINT16_MAX, current -1, remaining -1 (MAVLink's "unknown")
        mav.sys_status_send(SENSORS_PRESENT, SENSORS_PRESENT, SENSORS_HEALTH, 200, 65535, -1, -1, 0, 0, 0, 0, 0, 0)
    if link.due("EXTENDED_SYS_STATE", t):
        mav.extended_sys_state_send(0, landed_state(vs))
    if link.due("ATTITUDE", t):
        p, q, r = kin.body_rates_frd
        mav.attitude_send(boot_ms, kin.roll, kin.pitch, kin.yaw, p, q, r)
    if link.due("LOCAL_POSITION_NED", t):
        mav.local_position_ned_send(boot_ms, n, e, d, vn, ve, vd)
    lat, lon, alt = frame.geodetic((n, e, d))
    above_home = frame.relative_alt(d)
    if link.due("GLOBAL_POSITION_INT", t):
        hdg = int(math.degrees(kin.yaw) % 360.0 * 100)
        mav.global_position_int_send(
            boot_ms, int(lat * 1e7), int(lon * 1e7), int(alt * 1000), int(above_home * 1000),
            int(vn * 100), int(ve * 100), int(vd * 100), hdg,
        )
    if link.due("GPS_RAW_INT", t):
        speed = int(math.hypot(vn, ve) * 100)
        mav.gps_raw_int_send(int(t * 1e6), 3, int(lat * 1e7), int(lon * 1e7), int(alt * 1000), 70, 100, speed, 65535, 14)
    if link.due("ALTITUDE", t):
        mav.altitude_send(int(t * 1e6), alt, alt, -d, above_home, above_home, float("nan"))
    if link.due("HOME_POSITION", t):
        send_home(link, t, frame)
    if link.due("GPS_GLOBAL_ORIGIN", t):
        send_global_origin(link, t, frame)

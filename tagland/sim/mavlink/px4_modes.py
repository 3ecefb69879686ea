"""PX4's MAVLink flight-mode encoding: HEARTBEAT.custom_mode <-> tagland.types.FlightMode.

PX4 packs its mode into the 32-bit `custom_mode` as the union `px4_custom_mode`
(src/modules/commander/px4_custom_mode.h): bits 16-23 hold the main mode, bits 24-31 the
sub mode (used by AUTO). MAVSDK, QGroundControl and MAVProxy decode it this way when the
HEARTBEAT says MAV_AUTOPILOT_PX4, and they request a mode with MAV_CMD_DO_SET_MODE
(param1 = base mode with MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, param2 = main, param3 = sub).
"""

from __future__ import annotations

from tagland.types import FlightMode

# main modes (PX4_CUSTOM_MAIN_MODE_*)
MAIN_MANUAL = 1
MAIN_ALTCTL = 2
MAIN_POSCTL = 3
MAIN_AUTO = 4
MAIN_ACRO = 5
MAIN_OFFBOARD = 6
MAIN_STABILIZED = 7

# AUTO sub modes (PX4_CUSTOM_SUB_MODE_AUTO_*)
SUB_AUTO_READY = 1
SUB_AUTO_TAKEOFF = 2
SUB_AUTO_LOITER = 3
SUB_AUTO_MISSION = 4
SUB_AUTO_RTL = 5
SUB_AUTO_LAND = 6
SUB_AUTO_PRECLAND = 9

# MAV_MODE_FLAG bits of HEARTBEAT.base_mode
FLAG_CUSTOM_MODE_ENABLED = 1
FLAG_AUTO_ENABLED = 4
FLAG_GUIDED_ENABLED = 8
FLAG_STABILIZE_ENABLED = 16
FLAG_MANUAL_INPUT_ENABLED = 64
FLAG_SAFETY_ARMED = 128

_TO_PX4: dict[FlightMode, tuple[int, int]] = {
    FlightMode.MANUAL: (MAIN_MANUAL, 0),
    FlightMode.POSITION: (MAIN_POSCTL, 0),
    FlightMode.TAKEOFF: (MAIN_AUTO, SUB_AUTO_TAKEOFF),
    FlightMode.HOLD: (MAIN_AUTO, SUB_AUTO_LOITER),
    FlightMode.OFFBOARD: (MAIN_OFFBOARD, 0),
    FlightMode.LAND: (MAIN_AUTO, SUB_AUTO_LAND),
    FlightMode.RTL: (MAIN_AUTO, SUB_AUTO_RTL),
    # a vehicle on the ground that nobody commanded yet: PX4 reports AUTO.READY
    FlightMode.UNKNOWN: (MAIN_AUTO, SUB_AUTO_READY),
}


def encode_custom_mode(mode: FlightMode) -> int:
    """FlightMode -> HEARTBEAT.custom_mode as PX4 sends it."""
    main, sub = _TO_PX4[mode]
    return (main << 16) | (sub << 24)


def decode_custom_mode(custom_mode: int) -> FlightMode:
    """HEARTBEAT.custom_mode of a PX4 vehicle -> FlightMode (UNKNOWN for modes tagland does not use)."""
    main = (int(custom_mode) >> 16) & 0xFF
    sub = (int(custom_mode) >> 24) & 0xFF
    return mode_of(main, sub)


def mode_of(main: int, sub: int) -> FlightMode:
    """(main, sub) as in MAV_CMD_DO_SET_MODE param2/param3 -> FlightMode."""
    if main == MAIN_OFFBOARD:
        return FlightMode.OFFBOARD
    if main == MAIN_MANUAL:
        return FlightMode.MANUAL
    if main == MAIN_POSCTL:
        return FlightMode.POSITION
    if main == MAIN_AUTO:
        return {
            SUB_AUTO_TAKEOFF: FlightMode.TAKEOFF,
            SUB_AUTO_LOITER: FlightMode.HOLD,
            SUB_AUTO_LAND: FlightMode.LAND,
            SUB_AUTO_RTL: FlightMode.RTL,
        }.get(sub, FlightMode.UNKNOWN)
    return FlightMode.UNKNOWN


def base_mode(mode: FlightMode, armed: bool) -> int:
    """HEARTBEAT.base_mode flags PX4 sets for `mode` (custom mode always enabled)."""
    flags = FLAG_CUSTOM_MODE_ENABLED | FLAG_STABILIZE_ENABLED
    if mode in (FlightMode.TAKEOFF, FlightMode.HOLD, FlightMode.LAND, FlightMode.RTL, FlightMode.UNKNOWN):
        flags |= FLAG_AUTO_ENABLED | FLAG_GUIDED_ENABLED
    elif mode == FlightMode.OFFBOARD:
        flags |= FLAG_GUIDED_ENABLED
    else:
        flags |= FLAG_MANUAL_INPUT_ENABLED
    if armed:
        flags |= FLAG_SAFETY_ARMED
    return flags

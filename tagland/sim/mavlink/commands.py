"""The served vehicle's MAV_CMDs: arm/disarm, take-off, land, mode changes, message intervals and
requests, as PX4's commander and mavlink module answer them (one MAV_RESULT each).

`server` is the MavlinkServer: its autopilot, PX4 parameters, local frame and `say` (STATUSTEXT).
"""

from __future__ import annotations

import math

from tagland.sim.mavlink import px4_modes
from tagland.sim.mavlink.link import Link
from tagland.sim.mavlink.telemetry import send_autopilot_version, send_global_origin, send_home
from tagland.types import FlightMode

# MAVLink constants used here (ids from common.xml), spelled out to keep pymavlink imports lazy.
CMD_NAV_RETURN_TO_LAUNCH = 20
CMD_NAV_LAND = 21
CMD_NAV_TAKEOFF = 22
CMD_DO_SET_MODE = 176
CMD_COMPONENT_ARM_DISARM = 400
CMD_SET_MESSAGE_INTERVAL = 511
CMD_REQUEST_MESSAGE = 512
CMD_REQUEST_AUTOPILOT_CAPABILITIES = 520
RESULT_ACCEPTED, RESULT_TEMP_REJECTED, RESULT_DENIED, RESULT_UNSUPPORTED, RESULT_FAILED = 0, 1, 2, 3, 4
MSG_IDS = {
    0: "HEARTBEAT", 1: "SYS_STATUS", 24: "GPS_RAW_INT", 30: "ATTITUDE", 32: "LOCAL_POSITION_NED",
    33: "GLOBAL_POSITION_INT", 49: "GPS_GLOBAL_ORIGIN", 141: "ALTITUDE", 242: "HOME_POSITION",
    245: "EXTENDED_SYS_STATE",
}
FORCE_DISARM = 21196.0  # MAV_CMD_COMPONENT_ARM_DISARM param2: PX4 disarms even in the air
SEVERITY_CRITICAL, SEVERITY_WARNING, SEVERITY_INFO = 2, 4, 6
# the commands that change the vehicle's mode: a mode change after one was asked for, not a failsafe
MODE_COMMANDS = frozenset({CMD_COMPONENT_ARM_DISARM, CMD_NAV_TAKEOFF, CMD_NAV_LAND, CMD_DO_SET_MODE,
                           CMD_NAV_RETURN_TO_LAUNCH})


def run_command(server, link: Link, msg, t: float) -> int:
    """One COMMAND_LONG / COMMAND_INT for the vehicle: the MAV_RESULT to acknowledge it with."""
    cmd = msg.command
    p = [msg.param1, msg.param2, msg.param3, msg.param4]
    ap = server.autopilot
    if cmd == CMD_COMPONENT_ARM_DISARM:
        if p[0] == 1.0:
            if ap.arm():
                return RESULT_ACCEPTED
            refusal = getattr(ap, "arm_refusal", None)
            if refusal:  # PX4: preflight checks failed; the reason goes out as STATUSTEXT
                server.say(refusal, SEVERITY_CRITICAL)
                return RESULT_TEMP_REJECTED
            return RESULT_DENIED
        if p[1] == FORCE_DISARM:
            return RESULT_ACCEPTED if ap.disarm(force=True) else RESULT_DENIED
        if ap.disarm():
            return RESULT_ACCEPTED
        server.say("Disarming denied: not landed", SEVERITY_CRITICAL)  # Commander::disarm
        return RESULT_DENIED
    if cmd == CMD_NAV_TAKEOFF:
        # param7 is an AMSL altitude in PX4; NaN means MIS_TAKEOFF_ALT above home (what MAVSDK sends)
        alt_amsl = msg.param7 if kind_is_long(msg) else msg.z
        alt = server.params["MIS_TAKEOFF_ALT"]
        if math.isfinite(alt_amsl):
            alt = float(alt_amsl) - server.frame.home_geodetic()[2]
        if not ap.state().armed or alt <= 0.0:
            return RESULT_DENIED
        return RESULT_ACCEPTED if ap.takeoff(alt) else RESULT_DENIED
    if cmd == CMD_NAV_LAND:
        return RESULT_ACCEPTED if ap.state().armed and ap.land() else RESULT_DENIED
    if cmd == CMD_DO_SET_MODE:
        if not int(p[0]) & px4_modes.FLAG_CUSTOM_MODE_ENABLED:
            return RESULT_UNSUPPORTED
        return _set_mode(server, px4_modes.mode_of(int(p[1]), int(p[2])))
    if cmd == CMD_SET_MESSAGE_INTERVAL:
        name = MSG_IDS.get(int(p[0]))
        if name is None:
            return RESULT_UNSUPPORTED
        interval_us = p[1]
        link.rates_hz[name] = (
            0.0 if interval_us < 0 else (1e6 / interval_us if interval_us > 0 else link.rates_hz.get(name, 1.0))
        )
        return RESULT_ACCEPTED
    if cmd == CMD_REQUEST_MESSAGE:
        msg_id = int(p[0])
        if msg_id == 148:
            send_autopilot_version(link)
        elif msg_id == 242:
            send_home(link, t, server.frame)
        elif msg_id == 49:
            send_global_origin(link, t, server.frame)
        elif msg_id in MSG_IDS:
            link.last_sent.pop(MSG_IDS[msg_id], None)
        else:
            return RESULT_UNSUPPORTED
        return RESULT_ACCEPTED
    if cmd == CMD_REQUEST_AUTOPILOT_CAPABILITIES:
        send_autopilot_version(link)
        return RESULT_ACCEPTED
    return RESULT_UNSUPPORTED


def _set_mode(server, mode: FlightMode) -> int:
    ap = server.autopilot
    if mode == FlightMode.HOLD:
        ok = ap.state().armed and ap.hold()
    elif mode == FlightMode.OFFBOARD:
        ok = ap.start_offboard()
    elif mode == FlightMode.LAND:
        ok = ap.state().armed and ap.land()
    elif mode == FlightMode.TAKEOFF:
        ok = ap.state().armed and ap.takeoff(server.params["MIS_TAKEOFF_ALT"])
    elif mode == FlightMode.RTL and hasattr(ap, "return_to_launch"):
        ok = ap.state().armed and ap.return_to_launch()
    elif mode == FlightMode.POSITION and hasattr(ap, "position_mode"):
        ok = ap.position_mode()
    else:
        return RESULT_UNSUPPORTED
    return RESULT_ACCEPTED if ok else RESULT_DENIED


def kind_is_long(msg) -> bool:
    return msg.get_type() == "COMMAND_LONG"

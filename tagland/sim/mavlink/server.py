"""Any `tagland.flight.autopilot.Autopilot` served as a PX4-dialect MAVLink vehicle.

What MAVSDK, QGroundControl and MAVProxy need from a PX4 vehicle, and nothing more:
HEARTBEAT (MAV_AUTOPILOT_PX4, compid 1, PX4 custom-mode encoding), SYS_STATUS,
EXTENDED_SYS_STATE, GLOBAL_POSITION_INT, LOCAL_POSITION_NED, ATTITUDE, GPS_RAW_INT,
HOME_POSITION, GPS_GLOBAL_ORIGIN (positions in PX4's local frame: NED from the EKF origin, home
set at arming, `local_frame`), AUTOPILOT_VERSION, COMMAND_ACK for COMMAND_LONG/COMMAND_INT (arm/disarm,
takeoff, land, do_set_mode, message intervals/requests), the parameter protocol (PX4's names
and defaults: the autopilot's own live PX4 parameters when it has them, sim/px4_params.py, so a
PARAM_SET changes the vehicle and persists for the run; its tuning read-only, see
`px4_param_table`), MAVLink FTP answered with a NAK (`ftp`: no files, so clients fall back to the
parameter protocol at once), SET_ATTITUDE_TARGET while offboard, ATTITUDE_TARGET (the thrust the
autopilot commands, e.g. in HOLD), TIMESYNC, and PX4's offboard-loss failsafe: in OFFBOARD, no
SET_ATTITUDE_TARGET for COM_OF_LOSS_T seconds runs PX4's chain from COM_OBL_RC_ACT
(flight/failsafe.py; PX4's default 0 "Position" without RC ends in NAV_RCL_ACT's Return) and says
so in a STATUSTEXT. An autopilot with `arm_refusal` set refuses arming as PX4's preflight checks
do: COMMAND_ACK TEMPORARILY_REJECTED and the reason in a STATUSTEXT (commander/Commander.cpp,
`Commander::arm`). Disarming in the air needs PX4's force code 21196. The MAV_CMDs themselves are answered in `commands`.

Everything runs in the caller's thread: call `step(t)` every few milliseconds with the
vehicle time t (seconds; the simulator's clock, equal to wall time when served in real time).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

from tagland.flight.failsafe import offboard_loss_action
from tagland.frames import euler_to_quaternion_wxyz, quaternion_wxyz_to_euler
from tagland.sim.mavlink import ftp
from tagland.sim.mavlink.commands import MODE_COMMANDS, RESULT_DENIED, run_command
from tagland.sim.mavlink.decode import Accepted, Rejected
from tagland.sim.mavlink.px4_param_table import autopilot_params
from tagland.sim.mavlink.link import Link, LinkUrl, open_link
from tagland.sim.mavlink.local_frame import LocalFrame
from tagland.sim.mavlink.telemetry import publish_streams
from tagland.sim.mavlink.timesync import Px4Timesync, landing_target_age
from tagland.sim.px4_params import PARAM_INT32, PX4Params
from tagland.types import FlightMode, VehicleState
from tagland.flight.autopilot import Autopilot
from tagland.flight.failsafe import offboard_lost

__all__ = ["MavlinkServer", "FailsafeEvent"]



@dataclass(frozen=True)
class FailsafeEvent:
    t: float
    reason: str
    action: FlightMode


class MavlinkServer:
    def __init__(
        self,
        autopilot: Autopilot,
        kinematics: Callable[[], VehicleState],  # the true pose in the caller's world NED, and rates
        mavlink_url: LinkUrl,
        gcs_url: LinkUrl | None = None,
        origin: tuple[float, float, float] = (47.397742, 8.545594, 488.0),
        ekf_origin_offset_ned: tuple[float, float, float] = (0.0, 0.0, 0.0),
        takeoff_altitude_m: float = 2.5,
        offboard_loss_timeout_s: float = 1.0,
        px4_params: dict[str, float] | None = None,
    ) -> None:
        self.autopilot = autopilot
        self.kinematics = kinematics
        # The EKF origin (PX4 SITL's default location): where the vehicle stood when the server
        # started (its power-on), moved by `ekf_origin_offset_ned` (world NED m) for a vehicle whose
        # EKF initialised elsewhere; LOCAL_POSITION_NED is from it, home is set at arming (local_frame.py).
        start = kinematics().position_ned or (0.0, 0.0, 0.0)
        self.frame = LocalFrame(origin, tuple(float(s + o) for s, o in zip(start, ekf_origin_offset_ned)))
        # PX4's parameters: the autopilot's own live ones (the simulator's), else a set of our own with
        # PX4's defaults; its tuning read-only under PX4's names
        own = getattr(autopilot, "px4", None)
        self.params: PX4Params = own if isinstance(own, PX4Params) else PX4Params(
            {"MIS_TAKEOFF_ALT": takeoff_altitude_m, "COM_OF_LOSS_T": offboard_loss_timeout_s, **(px4_params or {})})
        self.read_only = {k: v for k, v in autopilot_params(autopilot).items() if k not in self.params}
        self.links: list[Link] = [open_link("--mavlink", mavlink_url)]
        if gcs_url is not None:
            self.links.append(open_link("--gcs", gcs_url))
        self.last_target_t: float | None = None
        self.failsafes: list[FailsafeEvent] = []
        self.attitude_targets = 0
        self.drop_setpoints, self.setpoints_dropped = False, 0  # the served vehicle's link_loss fault
        self.landing_targets: list[tuple[float, dict]] = []  # the latest LANDING_TARGET messages received
        self.landing_target_ages: list[float] = []  # how old PX4's precland finds each (inf: in the future)
        self.timesync = Px4Timesync()
        self._pending_text: list[tuple[int, str]] = []
        self._prev_mode: FlightMode | None = None
        self._mode_cmd_t = -1.0  # vehicle time of the last mode change a client asked for
        self._last_check_t = 0.0
        self.rejected: list[str] = []  # the latest reasons the decoding boundary refused a message
        self.rejected_count = 0
        self.internal_errors: list[str] = []  # exceptions of ours while handling a checked message (a bug)

    # ---- the loop ---------------------------------------------------------------------------

    def step(self, t: float) -> None:
        """Handle everything that arrived, run the offboard-loss check, send what is due."""
        for link in self.links:
            for item in link.inbox.read(self.param_table()):  # the decoding boundary: checked, bounded
                link.last_heard = t
                self._receive(link, item, t)
        self._check_offboard_loss(t)
        state = self.autopilot.state()
        kin = self.local_kinematics()
        self.frame.track_home(state.armed, state.landed, kin.position_ned)
        for link in self.links:
            publish_streams(link, t, state, kin, self.frame)
            for severity, text in self._pending_text:
                link.mav.statustext_send(severity, text.encode()[:50])
            if link.due("ATTITUDE_TARGET", t):
                self._send_attitude_target(link, t)
            if link.due("TIMESYNC", t):
                link.mav.timesync_send(*self.timesync.request(t))
        self._pending_text.clear()

    def local_kinematics(self) -> VehicleState:
        """The pose the vehicle reports: its position in the local frame (NED from the EKF origin)."""
        kin = self.kinematics()
        return dataclasses.replace(kin, position_ned=self.frame.local(kin.position_ned or (0.0, 0.0, 0.0)))

    def input_report(self) -> dict:
        """What the decoding boundary refused or dropped, for the flight's summary."""
        inboxes = [link.inbox for link in self.links]
        return {"mavlink_input": {
            "rejected": self.rejected_count, "latest_rejections": self.rejected[-5:],
            "undecodable": sum(i.undecodable for i in inboxes), "dropped_in_floods": sum(i.dropped for i in inboxes),
            "internal_errors": self.internal_errors[-5:], "library_output": [x for i in inboxes for x in i.library_output],
        }}

    def close(self) -> None:
        for link in self.links:
            try:
                link.conn.close()
            except OSError:
                pass

    def _send_attitude_target(self, link: Link, t: float) -> None:
        """ATTITUDE_TARGET: the attitude and collective thrust the autopilot is commanding (PX4's
        mavlink stream ATTITUDE_TARGET from vehicle_attitude_setpoint: thrust_body[2] negated)."""
        ap = self.autopilot
        thrust = getattr(ap, "collective", None)
        sp = getattr(ap, "attitude_setpoint", None)
        if thrust is None or sp is None:
            return
        q = list(euler_to_quaternion_wxyz(*sp))
        link.mav.attitude_target_send(int(t * 1000) & 0xFFFFFFFF, 0x07, q, 0.0, 0.0, 0.0, float(thrust))

    def landing_target_fresh(self, age_s: float) -> bool:
        """navigator/precland.cpp: a target older than PLD_BTOUT is lost."""
        return age_s <= self.params["PLD_BTOUT"]

    def say(self, text: str, severity: int = 4) -> None:
        """Queue a STATUSTEXT for every link (severity 4 = MAV_SEVERITY_WARNING)."""
        if len(self._pending_text) < 10:  # a flood of rejections must not become a flood of replies
            self._pending_text.append((severity, text))

    # ---- PX4 offboard-loss failsafe ---------------------------------------------------------

    def _check_offboard_loss(self, t: float) -> None:
        """PX4's offboard-loss failsafe. An autopilot that runs its own (the simulator's does, on
        COM_OF_LOSS_T) may act first: a switch out of OFFBOARD that no client asked for while
        setpoints were overdue is reported as the same failsafe."""
        mode = self.autopilot.state().mode
        timeout = self.params["COM_OF_LOSS_T"]
        if offboard_lost(mode, self.last_target_t, t, timeout):
            chain = offboard_loss_action(self.params["COM_OBL_RC_ACT"], self.params["NAV_RCL_ACT"],
                                         position_without_rc=getattr(self.autopilot, "position_without_rc", False))
            self._fail_safe_to(chain.action)
            self._failsafe(t, timeout, self.autopilot.state().mode if self.autopilot.state().armed else chain.action)
        elif (
            self._prev_mode == FlightMode.OFFBOARD
            and mode != FlightMode.OFFBOARD
            and self._mode_cmd_t < self._last_check_t
            and (self.last_target_t is None or t - self.last_target_t > 0.9 * timeout)
        ):
            self._failsafe(t, timeout, mode)
        self._prev_mode = self.autopilot.state().mode
        self._last_check_t = t

    def _fail_safe_to(self, action) -> None:
        """An autopilot without its own failsafe (a test double): do what PX4 would."""
        ap = self.autopilot
        if action == "disarm":
            ap.disarm()
        elif action == FlightMode.LAND:
            ap.land()
        elif action == FlightMode.RTL and hasattr(ap, "return_to_launch"):
            ap.return_to_launch() or ap.land()
        else:
            ap.hold()

    def _failsafe(self, t: float, timeout: float, action) -> None:
        reason = f"offboard lost: no setpoint for {timeout:.1f} s"
        action = action if isinstance(action, FlightMode) else FlightMode.UNKNOWN
        self.failsafes.append(FailsafeEvent(t, reason, action))
        self.say(f"Failsafe: offboard lost ({timeout:.1f} s): {action.value}")

    # ---- incoming messages ------------------------------------------------------------------

    def _receive(self, link: Link, item: Accepted | Rejected, t: float) -> None:
        """One checked message: a rejected one is answered, never acted on; the server never dies of it."""
        msg = item.msg
        if isinstance(item, Rejected):
            self.rejected.append(item.reason)
            del self.rejected[:-20]
            self.rejected_count += 1
            self.say(f"rejected: {item.reason}", severity=3)  # MAV_SEVERITY_ERROR
            if msg.get_type() in ("COMMAND_LONG", "COMMAND_INT"):
                link.mav.command_ack_send(msg.command, RESULT_DENIED, 0, 0, msg.get_srcSystem(), msg.get_srcComponent())
            elif msg.get_type() == "PARAM_SET" and msg.param_id in self.param_table():
                self._send_param(link, msg.param_id)  # PX4 answers a refused set with the value kept
            return
        try:
            self._handle(link, msg, t, item.param_value)
        except Exception as exc:  # noqa: BLE001 -- a bug of ours: reported and counted, the flight goes on
            self.internal_errors.append(f"{msg.get_type()}: {exc.__class__.__name__}: {exc}"[:200])
            self.say(f"internal error on {msg.get_type()}", severity=2)

    def _handle(self, link: Link, msg, t: float, param_value: float | None = None) -> None:
        kind = msg.get_type()
        if kind in ("COMMAND_LONG", "COMMAND_INT"):
            if msg.target_system in (0, 1) and msg.target_component in (0, 1):
                result = self._command(link, msg, t)
                link.mav.command_ack_send(msg.command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent())
        elif kind == "SET_ATTITUDE_TARGET":
            if msg.target_system in (0, 1) and self.drop_setpoints:  # a link_loss fault (sim.world_effects)
                self.setpoints_dropped += 1
            elif msg.target_system in (0, 1):
                self._attitude_target(msg, t)
        elif kind == "PARAM_REQUEST_READ":
            name = msg.param_id if msg.param_index < 0 else self._param_name(msg.param_index)
            if name in self.param_table():
                self._send_param(link, name)
        elif kind == "PARAM_REQUEST_LIST":
            for name in self.param_table():
                self._send_param(link, name)
        elif kind == "PARAM_SET":  # checked at the boundary: a known name, a value in its range
            if msg.param_id in self.read_only:
                self.say(f"{msg.param_id} is read-only in the simulator")
            else:
                self.params.set(msg.param_id, param_value)
            self._send_param(link, msg.param_id)
        elif kind == "FILE_TRANSFER_PROTOCOL":  # no files: NAK at once, so clients use the param protocol
            answer = ftp.reply(msg.payload) if msg.target_system in (0, 1) else None
            if answer is not None:
                link.mav.file_transfer_protocol_send(0, msg.get_srcSystem(), msg.get_srcComponent(), list(answer))
        elif kind == "MISSION_REQUEST_LIST":  # QGC/MAVProxy download missions on connect: there are none
            link.mav.mission_count_send(msg.get_srcSystem(), msg.get_srcComponent(), 0,
                                        getattr(msg, "mission_type", 0))
        elif kind == "LANDING_TARGET":  # a companion's vision for precision landing: kept, and judged
            self.landing_targets.append((t, msg.to_dict()))
            del self.landing_targets[:-100]
            self.landing_target_ages.append(landing_target_age(self.timesync, msg.time_usec, t))
            del self.landing_target_ages[:-100]
        elif kind == "TIMESYNC":
            reply = self.timesync.handle(msg.tc1, msg.ts1, t)
            if reply is not None:
                link.mav.timesync_send(*reply)
        elif kind == "PING" and msg.target_system == 0:
            link.mav.ping_send(msg.time_usec, msg.seq, msg.get_srcSystem(), msg.get_srcComponent())

    def _attitude_target(self, msg, t: float) -> None:
        """SET_ATTITUDE_TARGET (quaternion w, x, y, z of body FRD in world NED, thrust 0..1)."""
        if msg.type_mask & 0x80:  # ATTITUDE_TARGET_TYPEMASK_ATTITUDE_IGNORE: rates only, unsupported
            return
        roll, pitch, yaw = quaternion_wxyz_to_euler(*msg.q)  # finite and ~unit: checked at the boundary
        thrust = max(0.0, min(1.0, float(msg.thrust)))
        self.autopilot.set_attitude_target(roll, pitch, yaw, thrust, t)
        self.last_target_t = t
        self.attitude_targets += 1

    def _command(self, link: Link, msg, t: float) -> int:
        if msg.command in MODE_COMMANDS:
            self._mode_cmd_t = t
        return run_command(self, link, msg, t)

    # ---- parameters -------------------------------------------------------------------------

    def param_table(self) -> dict[str, tuple[float, int]]:
        """Every parameter a client sees: {name: (value, MAV_PARAM_TYPE)}, settable ones first."""
        return {**self.params.typed(), **self.read_only}

    def _param_name(self, index: int) -> str | None:
        names = list(self.param_table())
        return names[index] if 0 <= index < len(names) else None

    def _send_param(self, link: Link, name: str) -> None:
        table = self.param_table()
        value, ptype = table[name]
        names = list(table)
        if ptype == PARAM_INT32:  # MAVLink carries int params bytewise in the float field
            import struct

            wire = struct.unpack("<f", struct.pack("<i", int(value)))[0]
        else:
            wire = value
        link.mav.param_value_send(name.encode(), wire, ptype, len(names), names.index(name))

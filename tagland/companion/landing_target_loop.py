"""`tagland fly --landing-target-only`: tagland's eyes for an autopilot's own precision landing.

Never arms, never commands a mode: every frame with the board in view becomes one LANDING_TARGET
message (see landing_target.py for the frames). Runs until Ctrl-C, link loss or the end of the
camera stream.
"""

from __future__ import annotations

import asyncio
import time

from tagland.companion.landing_target import LandingTargetSender, landing_target_fields
from tagland.companion.vision_worker import VisionWorker
from tagland.flight.summary import FlightSummary, Outcome


async def run_landing_target(cfg, link, source, camera, board, say) -> dict:
    t0 = time.monotonic()
    vision = VisionWorker(source, camera, board, lambda t: link.state(), t0, cfg.decimate).start()
    sender = LandingTargetSender(link.system, cfg.landing_target_frame)
    say(f"tagland fly: sending LANDING_TARGET ({cfg.landing_target_frame} frame); Ctrl-C to stop")
    last_capture = None
    outcome, reason = "interrupted", "interrupted"
    try:
        while True:
            if link.link_lost.is_set():
                outcome, reason = Outcome.LINK_LOST, f"link lost: no heartbeat from the autopilot on {link.url}"
                break
            if vision.error == "camera stream ended":
                outcome, reason = Outcome.CAMERA, "camera stream ended"
                break
            vs = link.state()
            obs = vision.observation(vs)
            if obs.capture_time is not None and obs.capture_time != last_capture:
                last_capture = obs.capture_time
                fields = landing_target_fields(obs, link.position_ned(), vs.yaw, cfg.landing_target_frame,
                                               int((t0 + obs.capture_time) * 1e6))
                if fields is not None:
                    await sender.send(fields)
            await asyncio.sleep(0.01)
    except asyncio.CancelledError:
        pass
    finally:
        vision.stop()
    say(f"tagland fly: {reason}; {sender.sent} LANDING_TARGET messages sent")
    wall = round(time.monotonic() - t0, 3)
    return FlightSummary(
        outcome=outcome, outcome_reason=reason, flight_time_s=wall, wall_time_s=wall,
        realtime={"error": outcome == Outcome.LINK_LOST, "landing_targets_sent": sender.sent, "frames": vision.frames,
                  "frames_with_target": vision.frames_with_target},
    ).to_dict()

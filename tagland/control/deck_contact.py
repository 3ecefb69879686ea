"""Where the skids will meet the deck, judged to the last decimetres of the final approach (tagland.control.deck_law).

Committed with a steep lean, the descent itself takes away some of the lean's push: accelerating
down, the thrust (and with it the tilt's horizontal force) drops below hover; descending, the air
meets the tilted rotors from below and their drag pushes up the slope of the lean; and the
rotor-drag moment holds the attitude a few degrees short of its setpoint. Where keeping pace
already needs most of the touchdown tilt, the vehicle then falls behind the deck, and across it
that is fatal: on wind tuning index 23 it drifted 0.5 m/s across the deck within the last 0.3 s,
below the height where the relative speed alone still turned it away, met the deck 0.3 m off
its centre line (half width 0.5 m) and rolled over the side edge.

Two answers. The law asks for the push the descent takes away (tagland.control.deck_descent). And
`contact_reason` here judges the last decimetres, below `go_around_final_min_m` where nothing else does: it extrapolates
the deck's offset across its heading to the contact with the relative velocity, and where the
skids would slide on to (`contact_slide_s` of that speed), and balks while the skids are still high
enough to stop: a 1 m/s descent stops within ~0.2 m at PX4's 4 m/s^2 upward limit. A slide towards
the centre line is no danger. Tried and not kept: the relative acceleration in the extrapolation
(differenced from the relative velocities, low-passed 0.15 s): its noise predicted 0.6 m/s slides
where the truth was 0.1 m/s, and the balks turned 3-4 of the first 5 wind tuning landings into
timeouts (2 of 5 judged only below 0.4 m). The drift along the deck (a fast circle's, where the deck
is 3 m long) is not judged. Frames: world NE in, deck heading frame inside. Pure.
"""

from __future__ import annotations


from tagland.config.deck import AirframeConfig, DeckLawConfig
from tagland.control.airframe import tip_share
from tagland.frames import ned_to_heading


def contact_across(g: dict, d: DeckLawConfig, contact_h_m: float) -> tuple[float, float]:
    """(offset m, speed m/s) across the deck's heading at the predicted contact (the deck relative to the vehicle)."""
    vz = max(float(g["pose"].velocity_ned[2]), d.contact_min_rate_m_s)
    t_c = min(max(g["h"] - contact_h_m, 0.0) / vz, d.contact_horizon_s)
    heading = g["est"].heading_rad
    _, x = ned_to_heading(g["e"][0], g["e"][1], heading)
    _, v = ned_to_heading(g["v_rel"][0], g["v_rel"][1], heading)
    return x + v * t_c, v


def contact_reason(g: dict, d: DeckLawConfig, contact_h_m: float) -> str | None:
    """Why the skids would meet the deck, or come to rest on it, too far across it; None when they would not."""
    if g["age"] > d.coast_s:
        return None
    x, v = contact_across(g, d, contact_h_m)
    rest = x + v * d.contact_slide_s  # a slide towards the centre line is no danger, one away from it is
    if abs(x) > d.contact_across_max_m:
        return f"the skids would meet the deck {abs(x):.2f} m across its centre line"
    if abs(rest) > d.contact_across_max_m:
        return (f"the skids would meet the deck {abs(x):.2f} m across its centre line sliding {abs(v):.2f} m/s "
                f"{'away from' if x * v > 0.0 else 'across'} it")
    return None


def contact_tip_share(g: dict, veh, d: DeckLawConfig, a: AirframeConfig) -> float:
    """The share of the tipping energy a contact now would bring (tagland.control.airframe.tip_share): the
    vehicle's lean, its velocity over the deck, and at least the final approach's descent rate."""
    yaw, vz = getattr(veh, "yaw", None), getattr(veh, "vz", None)
    fwd, right = ned_to_heading(-g["v_rel"][0], -g["v_rel"][1], g["pose"].yaw if yaw is None else yaw)
    down = max(d.fast_rate_m_s, vz if vz is not None else 0.0)
    return tip_share(a, getattr(veh, "roll", 0.0) or 0.0, getattr(veh, "pitch", 0.0) or 0.0, fwd, right, down)

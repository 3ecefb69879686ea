"""The deck law's commit tests (tagland.control.deck_law): when the final approach may begin, and when it must end.

    commit_reason(g, veh, d, tilt_limit_deg, gust_m_s2, wind_m_s2) -> why a commit is safe now, or None
    final_off_reason(g, d)                              -> why a committed approach must go around, or None

`g` is the deck law's geometry of this step (DeckLaw._geometry: the deck relative to the vehicle in
world NED, its estimate, the tilt keeping pace needs); `d` the DeckLawConfig. Pure functions.
"""

from __future__ import annotations

import math

from tagland.config.deck import DeckLawConfig
from tagland.frames import ned_to_heading, tilt_deg


def touchdown_point(g: dict, d: DeckLawConfig) -> tuple[float, float]:
    """(along, across) the deck's heading, m: the deck centre relative to the vehicle at the predicted touchdown."""
    t_td = min(g["h"] / max(d.fast_rate_m_s, 0.1), d.touchdown_horizon_s)
    pn, pe = g["e"][0] + g["v_rel"][0] * t_td, g["e"][1] + g["v_rel"][1] * t_td
    return ned_to_heading(pn, pe, g["est"].heading_rad)


def commit_tilt_margin_deg(d: DeckLawConfig, wind_m_s2: float) -> float:
    """How far below the touchdown tilt keeping pace must stay for a commit, with the steady wind's push `wind_m_s2`."""
    return d.commit_tilt_margin_deg if wind_m_s2 > d.commit_margin_wind_m_s2 else 0.0


def commit_reason(g: dict, veh, d: DeckLawConfig, tilt_limit_deg: float, gust_m_s2: float,
                  wind_m_s2: float = 0.0, lean_limit_deg: float | None = None) -> str | None:
    """Why the final approach may begin now, or None. `tilt_limit_deg`: the touchdown tilt in the direction keeping
    pace leans, judged too at the steady wind's push (g["steady"]: that tilt and the limit in its direction);
    `lean_limit_deg`: the touchdown tilt in the direction the vehicle leans now (None: not judged)."""
    margin = commit_tilt_margin_deg(d, wind_m_s2)
    if g["age"] > d.fresh_s or g["need"] > tilt_limit_deg - margin:
        return None  # stale, or (in wind) keeping pace leaves too little tilt to correct with before the limit
    steady_need, steady_limit = g.get("steady", (0.0, math.inf))
    if steady_need > steady_limit:
        return None  # keeping pace at the steady wind's push needs more than the airframe touches down with: a lull
        # let it commit (wind 9100's trial 11: 12 deg to spare at the push now, -0.2 at the steady wind's), the push
        # came back in the final approach and the body hit the deck. Not with the in-wind margin: that refused lull
        # commits that land as often as the ones that crashed (docs/RESULTS.md, the deck pilot's thirteenth round)
    tilt = tilt_deg(veh.roll, veh.pitch)
    if tilt - g["need"] > d.commit_max_tilt_deg:
        return None  # a gust (or a correction) leans it beyond what keeping pace needs: wait for a lull
    if lean_limit_deg is not None and tilt > lean_limit_deg:
        return None  # leaning past what the airframe touches down with: committed at 26 deg towards a body corner
        # (24 deg there; wind tuning seed 3, trial 23), the vehicle met the deck in a gust and tipped over
    if gust_m_s2 > d.commit_max_gust_m_s2:
        return None  # a gust is blowing: it may drop or turn in the final second
    if math.hypot(*g["v_rel"]) > d.commit_max_rel_speed_m_s:
        return None  # sliding over the deck: a skid meeting it would trip the vehicle
    if g.get("tip", 0.0) > d.tip_share_max:
        return None  # leaning, sliding and descending so that a skid meeting the deck would tip it over
    k = 2.0 * g["sigma"]
    # over the deck now and at the predicted touchdown: closing on the centre, the damping brakes the closing
    # (a commit 0.41 m off, predicted to close to 0.11 m, touched down 0.43 m off)
    for along, across in (ned_to_heading(g["e"][0], g["e"][1], g["est"].heading_rad), touchdown_point(g, d)):
        if abs(across) + k > d.deck_half_width_m - d.commit_margin_m:
            return None
        if abs(along) + k > d.deck_half_length_m - d.commit_margin_m:
            return None
        if math.hypot(along, across) + k > d.commit_radius_m:
            return None
    return (f"height {g['h']:.2f} m, touchdown predicted {math.hypot(along, across):.2f} m from the deck "
            f"centre, tilt {tilt:.0f} deg, {g['need']:.0f} deg to keep pace")


def final_off_reason(g: dict, d: DeckLawConfig) -> str | None:
    """Committed, but the predicted touchdown drifted off: climb away while there is height to."""
    along, across = touchdown_point(g, d)
    off = math.hypot(along, across)
    if g["age"] > d.coast_s:
        return None
    if off > d.final_abort_offset_m:
        return f"the touchdown drifted {off:.2f} m from the deck centre in the final approach"
    rel = math.hypot(*g["v_rel"])
    if rel > d.final_abort_rel_speed_m_s:  # a gust: the skids would meet a deck sliding under them
        return f"the deck slides {rel:.2f} m/s under the vehicle in the final approach"
    return None

"""Descent law (paper eq. 11) and the final-approach / LAND trigger.

Two laws with the same three phases -- 'far' (slow rate), 'near' (fast rate), 'final' (trigger):

- ``pixel`` (the paper): on Pw, the tracked tag's pixel width. far while Pw < 77 px, near after,
  final once Pw > 100 px. Pw = f*S/h depends on the tag size S: when the 0.15 m small tag replaces
  the 0.5 m large one, Pw drops 3.3x at the same height and the law goes back to 'far'.
- ``range``: the same thresholds as heights above the tag, h_fast = f_ref*S_ref/77 = 1.33 m and
  h_final = f_ref*S_ref/100 = 1.03 m for the reference (0.5 m tag, fx 205.46 px), so on the large
  tag both laws agree; the height comes from the tag's known size (h = f*S/Pw) or its pose, so it
  does not care which tag is seen. Without a height (tag size unknown) it falls back to the pixel
  law, which is right for the reference tag.

Rates are downward speeds in m/s (NED +z).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from tagland.config.pilot import DescentConfig


@dataclass(frozen=True)
class DescentDecision:
    phase: str  # "far" | "near" | "final"
    rate_m_s: float  # commanded downward speed
    basis: str  # what decided it, for the reason strings, e.g. "Pw 81.0 px >= 77 px"


def decide(cfg: DescentConfig, pixel_width: float, height_m: float | None) -> DescentDecision:
    """Phase and rate from the tracked tag's pixel width and (for the range law) the height estimate."""
    if cfg.law == "range" and height_m is not None and math.isfinite(height_m) and height_m > 0.0:
        return _by_height(cfg, height_m)
    return _by_pixels(cfg, pixel_width)


def _by_pixels(cfg: DescentConfig, pw: float) -> DescentDecision:
    if not math.isfinite(pw) or pw <= 0.0:
        return DescentDecision("far", cfg.slow_rate_m_s, "no valid Pw")
    if pw > cfg.final_above_px:
        return DescentDecision("final", cfg.fast_rate_m_s, f"Pw {pw:.1f} px > {cfg.final_above_px:g} px")
    if pw >= cfg.fast_above_px:
        return DescentDecision("near", cfg.fast_rate_m_s, f"Pw {pw:.1f} px >= {cfg.fast_above_px:g} px")
    return DescentDecision("far", cfg.slow_rate_m_s, f"Pw {pw:.1f} px < {cfg.fast_above_px:g} px")


def _by_height(cfg: DescentConfig, h: float) -> DescentDecision:
    if h < cfg.final_height_m:
        return DescentDecision("final", cfg.fast_rate_m_s, f"height {h:.2f} m < {cfg.final_height_m:.2f} m")
    if h <= cfg.fast_height_m:
        return DescentDecision("near", cfg.fast_rate_m_s, f"height {h:.2f} m <= {cfg.fast_height_m:.2f} m")
    return DescentDecision("far", cfg.slow_rate_m_s, f"height {h:.2f} m > {cfg.fast_height_m:.2f} m")

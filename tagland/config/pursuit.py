"""The pursuit law's configuration (the 'pursuit' preset; tagland.control.pursuit), and the drag and wind fit
the deck pilot shares with it.

Frames: accelerations in m/s^2, the integral in world NED or along/across the deck's path, heights in m
above the tag.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from tagland.config.base import StrictModel


class PursuitConfig(StrictModel):
    """Deviation (the 'pursuit' preset): follow the deck by its velocity (tagland.control.pursuit).

    Off by default: then the matrix law flies, as in the 'paper' and 'tagland' presets. On: the tilt comes
    from a_cmd = k_hat v_deck + b_hat + a_deck + Kp(h) e + Kd v_rel + I (accelerations, m/s^2), and the
    descent rate is gated on being centred.
    """

    enabled: bool = Field(False, description="Fly the pursuit law instead of the cell command.")
    kp_far_per_s2: float = Field(0.8, ge=0.0, le=20.0, description="Kp at and above far_height_m, m/s^2 per m.")
    kp_near_per_s2: float = Field(1.5, ge=0.0, le=20.0, description="Kp at and below near_height_m, m/s^2 per m.")
    far_height_m: float = Field(4.0, gt=0.0, le=100.0, description="Kp schedule: far end, m above the tag.")
    near_height_m: float = Field(1.5, gt=0.0, le=100.0, description="Kp schedule: near end, m above the tag.")
    p_max_m_s2: float = Field(4.0, ge=0.0, le=30.0, description="Clamp of the proportional term, m/s^2.")
    offset_max_m: float = Field(10.0, gt=0.0, le=100.0, description="Offsets beyond this count as this, m.")
    kd_per_s: float = Field(1.0, ge=0.0, le=20.0, description="Damping on the relative velocity beyond the "
                            "vehicle's own drag, m/s^2 per m/s.")
    ki_per_s3: float = Field(0.3, ge=0.0, le=20.0, description="Integral of the offset (world NED), m/s^2 per m s.")
    integral_frame: Literal["ned", "path"] = Field(
        "ned", description="Frame of the integral: 'ned' (a steady push, e.g. wind) or 'path' (along/across the "
        "deck's velocity: a lag that turns with a deck on a circle; world NED while the deck is slow)."
    )
    integral_max_m_s2: float = Field(2.0, ge=0.0, le=30.0, description="Clamp of the integral term, m/s^2.")
    deck_filter_s: float = Field(0.3, ge=0.0, le=10.0, description="Low-pass of the deck velocity estimate, s.")
    deck_accel_filter_s: float = Field(0.6, ge=0.0, le=10.0, description="Low-pass of the deck's turn rate, s "
                                       "(its acceleration is turn rate x velocity: the centripetal one on a circle).")
    turn_min_speed_m_s: float = Field(0.5, ge=0.0, le=10.0, description="Turn rate measured above this deck speed.")
    turn_rate_max_rad_s: float = Field(2.0, ge=0.0, le=10.0, description="Clamp of the deck's turn rate, rad/s.")
    lead_s: float = Field(0.0, ge=0.0, le=3.0, description="Feed-forward of the deck's velocity turned this far "
                          "ahead (its filter's lag plus the vehicle's response), s.")
    deck_accel_max_m_s2: float = Field(6.0, ge=0.0, le=30.0, description="Clamp of the deck acceleration, m/s^2.")
    accel_feedforward: float = Field(1.0, ge=0.0, le=2.0, description="Weight of the deck acceleration feed-forward.")
    drag_prior_per_s: float = Field(1.0, ge=0.0, le=10.0, description="Drag coefficient k before any fit, 1/s "
                                    "(the vehicle's, not the simulator's: the fit replaces it in flight).")
    drag_estimate: bool = Field(True, description="Fit k and the wind's push online (recursive least squares).")
    wind_feedforward: bool = Field(True, description="Feed the fitted wind push forward.")
    drag_min_per_s: float = Field(0.1, ge=0.0, le=10.0, description="Lower bound of the fitted k, 1/s.")
    drag_max_per_s: float = Field(3.0, gt=0.0, le=20.0, description="Upper bound of the fitted k, 1/s.")
    drag_prior_var: float = Field(0.25, gt=0.0, le=100.0, description="RLS prior variance (and cap) of k.")
    wind_prior_var: float = Field(4.0, gt=0.0, le=1000.0, description="RLS prior variance (and cap) of b.")
    wind_max_m_s2: float = Field(6.0, ge=0.0, le=30.0, description="Bound of the fitted wind push, m/s^2.")
    drag_memory_s: float = Field(20.0, gt=0.0, le=1000.0, description="RLS forgetting time constant, s.")
    drag_min_speed_m_s: float = Field(0.3, ge=0.0, le=10.0, description="Fit only above this ground speed, m/s.")
    drag_accel_filter_s: float = Field(0.3, ge=0.0, le=10.0, description="Low-pass of the vehicle acceleration, s.")
    gate_radius_m: float = Field(0.0, ge=0.0, le=50.0, description="Descent gate: full rate within r = this + "
                                 "gate_radius_per_m x height of the deck centre, none beyond 2 r (0 = no gate).")
    gate_radius_per_m: float = Field(0.1, ge=0.0, le=5.0, description="Gate radius growth per m of height.")

    @model_validator(mode="after")
    def _ordered(self) -> "PursuitConfig":
        if self.drag_min_per_s > self.drag_max_per_s:
            raise ValueError(f"drag_min_per_s ({self.drag_min_per_s}) must not exceed drag_max_per_s")
        if not self.drag_min_per_s <= self.drag_prior_per_s <= self.drag_max_per_s:
            raise ValueError(f"drag_prior_per_s ({self.drag_prior_per_s}) must lie in [drag_min_per_s, drag_max_per_s]")
        return self

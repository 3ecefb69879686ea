"""The deck-estimate pilot's configuration (the 'deck' preset): the estimator and the law on it.

Frames: world NED; heights above the deck in m; angles in degrees unless the name says rad.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from tagland.config.base import StrictModel


class EstimatorConfig(StrictModel):
    """The deck estimator (tagland.control.deck_estimator) and the measurements it is fed (deck_measurement).

    Process noise q_* are spectral densities (variance per second) of the CTRA model's states; the
    measurement sigmas grow with the height above the deck (a 10 px tag at 8 m is coarse).
    """

    max_lag_s: float = Field(0.5, ge=0.0, le=2.0, description="Measurements up to this late are fused at their "
                             "own time (PX4's vision target estimator: 0.5 s).")
    gate_scale: float = Field(1.0, gt=0.0, le=100.0, description="NIS gate = this x the chi-square 99.9 % bound.")
    reinit_after_s: float = Field(1.0, gt=0.0, le=30.0, description="Every measurement rejected this long: "
                                  "start the track again from the newest.")
    init_position_var: float = Field(1.0, gt=0.0, le=1e4, description="Position variance before the first fix, m^2.")
    init_speed_sigma_m_s: float = Field(3.0, gt=0.0, le=40.0, description="Speed prior sigma, m/s.")
    init_turn_sigma_rad_s: float = Field(0.5, gt=0.0, le=3.0, description="Turn-rate prior sigma, rad/s.")
    init_accel_sigma_m_s2: float = Field(1.0, gt=0.0, le=15.0, description="Acceleration prior sigma, m/s^2.")
    q_position: float = Field(0.001, ge=0.0, le=100.0, description="Position process noise, m^2/s.")
    q_speed: float = Field(0.01, ge=0.0, le=100.0, description="Speed process noise, (m/s)^2/s.")
    q_heading: float = Field(0.001, ge=0.0, le=10.0, description="Heading process noise, rad^2/s.")
    q_turn: float = Field(0.02, ge=0.0, le=10.0, description="Turn-rate process noise, (rad/s)^2/s.")
    q_accel: float = Field(0.2, ge=0.0, le=100.0, description="Acceleration process noise, (m/s^2)^2/s.")
    q_heave: float = Field(0.05, ge=0.0, le=100.0, description="Vertical-speed process noise, (m/s)^2/s.")
    accel_tau_s: float = Field(2.0, gt=0.0, le=100.0, description="The along-track acceleration decays with this.")
    turn_tau_s: float = Field(10.0, gt=0.0, le=1000.0, description="The turn rate decays with this (coasting).")
    heave_tau_s: float = Field(1.0, gt=0.0, le=100.0, description="The vertical speed decays with this.")
    max_position_var: float = Field(100.0, gt=0.0, le=1e6, description="Cap of the position variance, m^2.")
    position_sigma_m: float = Field(0.03, gt=0.0, le=10.0, description="Board position sigma at the deck, m ...")
    position_sigma_per_m: float = Field(0.01, ge=0.0, le=1.0, description="... plus this per m of height.")
    depth_sigma_per_m: float = Field(0.02, ge=0.0, le=1.0, description="Board depth sigma per m of height.")
    yaw_sigma_rad: float = Field(0.03, gt=0.0, le=3.0, description="Board yaw sigma at the deck, rad ...")
    yaw_sigma_per_m: float = Field(0.02, ge=0.0, le=1.0, description="... plus this per m of height.")
    latency_sigma_s: float = Field(0.02, ge=0.0, le=1.0, description="Uncertainty of the frame time: adds the "
                                   "vehicle's speed x this to the position sigma.")
    camera_offset_frd_m: tuple[float, float, float] = Field(
        (0.0, 0.0, 0.162), description="The camera's position on the body, FRD, m (the Typhoon H480's gimbal: "
        "0.162 m below the base link)."
    )
    history_s: float = Field(3.0, gt=0.5, le=30.0, description="Vehicle states kept to place frames in time, s.")
    latency: Literal["estimate", "fixed"] = Field(
        "estimate", description="Camera latency: 'estimate' online from the data (frames stamped on arrival), or "
        "'fixed' at latency_s."
    )
    latency_s: float = Field(0.0, ge=0.0, le=1.0, description="The latency 'fixed' uses, and the estimate's start, s.")
    latency_max_s: float = Field(0.5, ge=0.0, le=1.0, description="Largest latency the estimate considers, s.")
    latency_step_s: float = Field(0.005, gt=0.0, le=0.1, description="Resolution of the latency search, s.")
    latency_window_s: float = Field(1.5, gt=0.2, le=10.0, description="Each fit of the deck's track spans this, s.")
    latency_memory_s: float = Field(20.0, gt=0.0, le=1000.0, description="The latency cost curve forgets with this, s.")

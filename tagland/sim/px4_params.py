"""The PX4 parameters of the simulated autopilot (PX4's names in the comments; see flight_controller.py)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class FlightControllerParams:
    xy_p: float = 0.95
    z_p: float = 1.0
    xy_vel_p: float = 1.8
    xy_vel_i: float = 0.4
    z_vel_p: float = 4.0
    z_vel_i: float = 2.0
    xy_vel_max: float = 5.0  # MPC_XY_CRUISE
    z_vel_max_up: float = 3.0
    z_vel_max_dn: float = 1.5
    tilt_max_deg: float = 45.0
    takeoff_speed: float = 1.5
    land_speed: float = 0.7
    att_p: tuple[float, float, float] = (6.5, 6.5, 2.8)
    rate_max_deg: tuple[float, float, float] = (220.0, 220.0, 200.0)
    rate_p: tuple[float, float, float] = (20.0, 20.0, 10.0)  # 1/s
    rate_i: tuple[float, float, float] = (40.0, 40.0, 20.0)  # 1/s^2 (I/P ~ 2 /s; PX4 MC_*RATE_I/P ~ 1.3)
    rate_i_lim: float = 30.0  # rad/s^2, ~1 N m (PX4 MC_*R_INT_LIM 0.3 of the torque authority)
    thr_min: float = 0.12  # MPC_THR_MIN
    offboard_loss_timeout: float = 1.0  # COM_OF_LOSS_T
    offboard_loss_action: str = "hold"  # "hold" or "land"
    disarm_after_land: float = 2.0  # COM_DISARM_LAND
    land_z_vel_max: float = 0.25  # LNDMC_Z_VEL_MAX
    land_xy_vel_max: float = 1.5  # LNDMC_XY_VEL_MAX
    land_rot_max_deg: float = 20.0  # LNDMC_ROT_MAX
    attitude_bias_std_deg: float = 0.3
    position_error_std_m: float = 0.05  # EKF position error (Gauss-Markov, see the module docstring)
    velocity_error_std_m_s: float = 0.05  # EKF velocity error
    estimate_error_tau_s: float = 2.0

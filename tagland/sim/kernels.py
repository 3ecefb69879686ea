"""The simulator's per-physics-step arithmetic, compiled (numba): the rotor wrench, the motor lag and
the flight controller's rate loop and mixer, each run 250 times a simulated second; and `run_steps`,
which runs several whole physics steps (MuJoCo's own mj_step included) in one call.

In plain Python these were most of a physics step (~60 of ~85 us on the dev machine, the MuJoCo
step itself ~8 us). They are the same float operations, in the same order, as the Python they
replace: numba compiles without fast-math, so there is no reassociation and no fused multiply-add,
and a flight's telemetry is the same to the byte. `min`/`max` and `abs` are written out as the
comparisons Python makes (NaN passes through as it did).

`cache=True`: the machine code is kept beside this file (`__pycache__`), so a process, or a batch
worker, loads it instead of compiling (compiling takes seconds; loading well under one).
Callers: sim/world.py (rotor wrench, motor lag, motor references, deck joints, `run_steps`),
sim/control_loops.py (rate loop, allocation, `matmul9`). Frames: as the callers' (MuJoCo NWU / FLU for the wrench, NED / FRD for the controller).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# layout of `rotor_wrench`'s constants (one float64 array: numba takes it without unboxing a tuple)
WRENCH_CONSTANTS = ("com_x", "com_y", "com_z", "motor_constant", "rotor_drag", "rolling_moment", "thrust_zero_airspeed",
                    "moment_constant", "frame_drag")  # then (x, y, z, direction) of each rotor about the CoM, FLU


def wrench_constants(com_flu, laws, frame_drag: float, rotors) -> np.ndarray:
    """The constants array of `rotor_wrench`: com (3), laws (kf, cd, mu, v0, km), frame drag, rotors (x, y, z, dir)."""
    return np.array([*com_flu, *laws, frame_drag, *(v for r in rotors for v in r)], dtype=np.float64)


@njit(cache=True)
def rotor_wrench(R, qv, wind_ned, motor_w, k):
    """Force and torque (world NWU, about the body CoM) of the six rotors and the frame drag.

    R: the body's xmat (world NWU <- body FLU, 9 floats row-major); qv: its free joint's velocity
    (NWU linear, FLU angular); wind_ned; motor_w: rotor speeds, rad/s; k: `wrench_constants`.
    Computed in the body frame, where every rotor axis is +z: v_parallel is the z component of each
    rotor's air-relative velocity and v_perpendicular its x, y part.
    """
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8]
    qx, qy, qz, wx, wy, wz = qv[0], qv[1], qv[2], qv[3], qv[4], qv[5]
    ax, ay, az = qx - wind_ned[0], qy + wind_ned[1], qz + wind_ned[2]  # air-relative velocity, NWU
    cx, cy, cz = k[0], k[1], k[2]
    # air-relative velocity of the CoM in the body frame: R^T v + w x com
    vx = r00 * ax + r10 * ay + r20 * az + (wy * cz - wz * cy)
    vy = r01 * ax + r11 * ay + r21 * az + (wz * cx - wx * cz)
    vz = r02 * ax + r12 * ay + r22 * az + (wx * cy - wy * cx)
    kf, cd, mu, v0, km = k[3], k[4], k[5], k[6], k[7]
    fx = fy = fz = tx = ty = tz = 0.0
    for i in range(6):
        px, py, pz, di = k[9 + 4 * i], k[10 + 4 * i], k[11 + 4 * i], k[12 + 4 * i]
        w = motor_w[i]
        ux = vx + (wy * pz - wz * py)
        uy = vy + (wz * px - wx * pz)
        uz = vz + (wx * py - wy * px)
        f = kf * w * w
        sc = 1.0 - (uz if uz >= 0.0 else -uz) / v0
        Fz = f * (0.0 if sc < 0.0 else (1.0 if sc > 1.0 else sc))
        drag, roll = -w * cd, w * mu  # per unit of in-plane air velocity
        Fx, Fy = drag * ux, drag * uy
        fx += Fx
        fy += Fy
        fz += Fz
        tx += py * Fz - pz * Fy - roll * ux
        ty += pz * Fx - px * Fz - roll * uy
        tz += px * Fy - py * Fx - di * f * km
    kd = k[8] * math.sqrt(vx * vx + vy * vy + vz * vz)
    fx -= kd * vx
    fy -= kd * vy
    fz -= kd * vz
    return (r00 * fx + r01 * fy + r02 * fz, r10 * fx + r11 * fy + r12 * fz, r20 * fx + r21 * fy + r22 * fz,
            r00 * tx + r01 * ty + r02 * tz, r10 * tx + r11 * ty + r12 * tz, r20 * tx + r21 * ty + r22 * tz)


@njit(cache=True)
def motor_references(u, armed, wmax, w0, w_ref):
    """w_ref = min(u * wmax + w0, wmax) of each motor command (NaN kept), or 0 when disarmed."""
    for i in range(6):
        w = u[i] * wmax + w0
        w_ref[i] = (wmax if wmax < w else w) if armed else 0.0


@njit(cache=True)
def motors_follow(motor_w, w_ref, up, down):
    """One physics step of each motor's first-order lag towards its reference (the exact step factors)."""
    for i in range(6):
        wi, ref = motor_w[i], w_ref[i]
        motor_w[i] = wi + (ref - wi) * (up if ref > wi else down)


@njit(cache=True)
def rate_torque(a, b, omega, landed, integ, g, J):
    """Body torque (FRD, N m) steering the attitude b towards a (9 floats each, NED <- FRD); omega: body rates.

    g: att_p (3), rate_p (3), rate_i (3), rate_max (3, rad/s), the integrator's limit, dt; integ: the
    rate integrator (3, updated in place); J: the inertia (3x3, FRD). The torque includes the
    gyroscopic term."""
    # M = a^T b; the error is vee(M - M^T) / 2
    m01 = a[0] * b[1] + a[3] * b[4] + a[6] * b[7]
    m02 = a[0] * b[2] + a[3] * b[5] + a[6] * b[8]
    m10 = a[1] * b[0] + a[4] * b[3] + a[7] * b[6]
    m12 = a[1] * b[2] + a[4] * b[5] + a[7] * b[8]
    m20 = a[2] * b[0] + a[5] * b[3] + a[8] * b[6]
    m21 = a[2] * b[1] + a[5] * b[4] + a[8] * b[7]
    e = (0.5 * (m21 - m12), 0.5 * (m02 - m20), 0.5 * (m10 - m01))
    i_lim, i_dt = g[12], g[13]
    alpha = np.empty(3)
    for i in range(3):
        lim = g[9 + i]
        rs = -g[i] * e[i]
        rs = lim if rs > lim else (-lim if rs < -lim else rs)
        err = rs - omega[i]
        if landed:
            integ[i] = 0.0
        else:
            v = integ[i] + g[6 + i] * err * i_dt
            integ[i] = i_lim if v > i_lim else (-i_lim if v < -i_lim else v)
        alpha[i] = g[3 + i] * err + integ[i]
    w0, w1, w2 = omega[0], omega[1], omega[2]
    a0, a1, a2 = alpha[0], alpha[1], alpha[2]
    jw0 = J[0, 0] * w0 + J[0, 1] * w1 + J[0, 2] * w2
    jw1 = J[1, 0] * w0 + J[1, 1] * w1 + J[1, 2] * w2
    jw2 = J[2, 0] * w0 + J[2, 1] * w1 + J[2, 2] * w2
    return (J[0, 0] * a0 + J[0, 1] * a1 + J[0, 2] * a2 + w1 * jw2 - w2 * jw1,
            J[1, 0] * a0 + J[1, 1] * a1 + J[1, 2] * a2 + w2 * jw0 - w0 * jw2,
            J[2, 0] * a0 + J[2, 1] * a1 + J[2, 2] * a2 + w0 * jw1 - w1 * jw0)


@njit(cache=True)
def _gain(f, col, weak, f_max):
    """computeDesaturationGain: the step along `col` that best unsaturates f."""
    k_min = k_max = 0.0
    for i in range(6):
        fi, vi = f[i], col[i]
        if (vi if vi >= 0.0 else -vi) < weak:
            continue
        if fi < 0.0:
            k = -fi / vi
        elif fi > f_max:
            k = (f_max - fi) / vi
        else:
            continue
        k_min = k if k < k_min else k_min
        k_max = k if k > k_max else k_max
    return k_min + k_max


@njit(cache=True)
def _desaturate(f, cols, weak, axis, f_max, reduce_only):
    """desaturateActuators, in place: a full step, then half of the remaining one (as PX4 does)."""
    col = cols[axis]
    g = _gain(f, col, weak[axis], f_max)
    if reduce_only and g > 0.0:  # the collective column is positive: g > 0 would raise thrust
        return
    for i in range(6):
        f[i] = f[i] + g * col[i]
    g = 0.5 * _gain(f, col, weak[axis], f_max)
    if g:
        for i in range(6):
            f[i] = f[i] + g * col[i]


@njit(cache=True)
def _saturated(f, fmax):
    """max(f) > fmax or min(f) < 0, with Python's max and min (the first extreme kept)."""
    hi = lo = f[0]
    for i in range(1, 6):
        hi = f[i] if f[i] > hi else hi
        lo = f[i] if f[i] < lo else lo
    return hi > fmax or lo < 0.0


@njit(cache=True)
def rotor_forces(total_force, tx, ty, tz, cols, weak, fmax):
    """Rotor thrusts (N, each in [0, fmax]) for [collective, tx, ty, tz], desaturated as PX4's MC_AIRMODE 0.

    cols: the pseudo-inverse's columns (4 x 6: F, tx, ty, tz); weak: 0.2 of each column's largest share."""
    f = np.empty(6)
    for i in range(6):
        f[i] = total_force * cols[0, i] + tx * cols[1, i] + ty * cols[2, i]
    if _saturated(f, fmax):
        _desaturate(f, cols, weak, 0, fmax, True)
        _desaturate(f, cols, weak, 1, fmax, False)
        _desaturate(f, cols, weak, 2, fmax, False)
    for i in range(6):
        f[i] = f[i] + tz * cols[3, i]
    if _saturated(f, fmax):
        _desaturate(f, cols, weak, 3, 1.15 * fmax, False)
        _desaturate(f, cols, weak, 0, fmax, True)
    for i in range(6):
        f[i] = 0.0 if f[i] < 0.0 else (fmax if f[i] > fmax else f[i])
    return f


@njit(cache=True)
def motor_commands(f, kf, w0, wmax):
    """Motor commands 0..1 of rotor thrusts f through the motor law w = sqrt(f / kf), w = wmax u + w0."""
    out = np.empty(6)
    for i in range(6):
        u = (math.sqrt(f[i] / kf) - w0) / wmax
        out[i] = 0.0 if u < 0.0 else (1.0 if u > 1.0 else u)
    return out


@njit(cache=True)
def rate_loop_and_mix(R_sp, R, omega, landed, integ, g, J, total_force, cols, weak, fmax, kf, w0, wmax):
    """`rate_torque`, then `rotor_forces` and `motor_commands` of it: one call a rate-loop step."""
    tx, ty, tz = rate_torque(R_sp, R, omega, landed, integ, g, J)
    return motor_commands(rotor_forces(total_force, tx, ty, tz, cols, weak, fmax), kf, w0, wmax)


def matmul9(a, b):
    """a @ b of two row-major 3x3 matrices (9-tuples): plain Python, and compiled as `_matmul9`."""
    a00, a01, a02, a10, a11, a12, a20, a21, a22 = a
    b00, b01, b02, b10, b11, b12, b20, b21, b22 = b
    return (a00 * b00 + a01 * b10 + a02 * b20, a00 * b01 + a01 * b11 + a02 * b21, a00 * b02 + a01 * b12 + a02 * b22,
            a10 * b00 + a11 * b10 + a12 * b20, a10 * b01 + a11 * b11 + a12 * b21, a10 * b02 + a11 * b12 + a12 * b22,
            a20 * b00 + a21 * b10 + a22 * b20, a20 * b01 + a21 * b11 + a22 * b21, a20 * b02 + a21 * b12 + a22 * b22)


def ned_state(qp, qv, R):
    """(pos, vel, R, omega) in world NED / body FRD of the vehicle's free joint (qpos 3, qvel 6: world NWU,
    body FLU) and its xmat (9, NWU <- FLU): plain Python on lists, and compiled as `_ned_state`."""
    return ((qp[0], -qp[1], -qp[2]), (qv[0], -qv[1], -qv[2]),
            (R[0], -R[1], -R[2], -R[3], R[4], R[5], -R[6], R[7], R[8]), (qv[3], -qv[4], -qv[5]))


_matmul9 = njit(cache=True)(matmul9)
_ned_state = njit(cache=True)(ned_state)


@njit(cache=True)
def deck_joint_errors(target, q):
    """Each deck joint's target minus its position, the yaw wrapped to [-pi, pi)."""
    e = np.empty(6)
    for i in range(6):
        e[i] = target[i] - q[i]
    e[2] = (e[2] + math.pi) % (2.0 * math.pi) - math.pi
    return e


@njit(cache=True)
def deck_joint_velocities(joints, q, v):
    """The joint-driven deck: v = feed + 10 (target - q) per joint, written into v (the MjData's qvel);
    joints: the six targets, then the six feed-forward velocities."""
    e = deck_joint_errors(joints[:6], q)
    for i in range(6):
        v[i] = joints[6 + i] + 10.0 * e[i]


@njit(cache=True)
def run_steps(n, mj_step, model, data, fc_phase, fc_every, rover_q, rover_v, joints, winds, R, qv, qp, xfrc,
              ncon, warnings, bad, motor_w, w_ref, lags, wrench_k, R_sp, R_bias, landed, force, integ, gains, J, cols,
              weak, rotor, out):
    """Up to n physics steps of sim/world.py `SimWorld._step`, while the autopilot only runs its rate loop on a
    setpoint that holds (FlightController.holds): the deck joints (n x 12: `deck_joint_velocities`), the autopilot's rate
    loop and mixer on its estimate (R_bias; R_sp, landed, force held), the motors, the rotor wrench in the wind
    (winds: n x 3, or 1 x 3 when steady), MuJoCo's mj_step (sim/mujoco_native.py). model, data: the structs'
    addresses; R, qv, qp, xfrc, ncon, warnings: views into the MjData; lags: the motor lag's (up, down) factors;
    rotor: (max rotor thrust, motor constant, idle and max rotor speed).

    Returns the number of steps run: n, or fewer when a step ends in a contact or with the warning `bad`
    counted (the caller takes over there). out: the vehicle's qpos, qvel and xmat (18) before the last
    rate-loop step, then that step's index (-1: none), then the NWU up velocity before the last step.
    """
    fmax, kf, w0, wmax = rotor[0], rotor[1], rotor[2], rotor[3]
    out[18] = -1.0
    for j in range(n):
        deck_joint_velocities(joints[j], rover_q, rover_v)
        if (fc_phase + j) % fc_every == 0:
            _, _, R_kin, omega = _ned_state(qp, qv, R)
            u = rate_loop_and_mix(R_sp, _matmul9(R_kin, R_bias), omega, landed, integ, gains, J, force, cols, weak,
                                  fmax, kf, w0, wmax)
            motor_references(u, True, wmax, w0, w_ref)
            out[0:3] = qp
            out[3:9] = qv
            out[9:18] = R
            out[18] = j
        motors_follow(motor_w, w_ref, lags[0], lags[1])
        f = rotor_wrench(R, qv, winds[j if winds.shape[0] > 1 else 0], motor_w, wrench_k)
        for i in range(6):
            xfrc[i] = f[i]
        out[19] = qv[2]
        mj_step(model, data)
        if warnings[bad] != 0 or ncon[0] != 0:
            return j + 1
    return n

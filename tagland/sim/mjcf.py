"""The MuJoCo model of the scenario, as MJCF text.

MuJoCo's world frame here is NWU (x north, y west, z up) so that it is right-handed with z up;
the vehicle body frame is the SDF's FLU. `tagland.sim.world` converts both to NED / FRD.

- `vehicle`: one free body with the composite mass/inertia of the Typhoon H480 SDF links; its
  colliding geoms are the two landing skids and the two leg struts (capsules standing in for the
  SDF's cylinders) and the body box. Rotor forces are applied by the world every step (xfrc_applied), not by actuators.
- `rover_x` / `rover_y` / `rover_yaw`: the rover as a chain of slide x, slide y and hinge z
  joints, then the deck on slide z (heave, up) and hinges y (pitch) and x (roll) about the centre
  of the board's top (MuJoCo FLU: +y hinge = NED pitch down, so the world negates it); the world
  sets all six joint velocities every step so that the deck follows the path and the deck motion
  and really carries whatever rests on it (a mocap body would not). The deck body is
  gravity-compensated, so heave does not sag.
- `board`: the 3 m x 1 m landing board on top of the deck, its top surface at `deck_top_m`.

Collision filtering: vehicle geoms (contype 2, conaffinity 1) collide with the ground and the
deck (contype 1, conaffinity 2), never with each other; the rover never collides with the ground.
"""

from __future__ import annotations

import numpy as np

from tagland.sim.hexacopter import HexacopterParams

# Clearpath Husky A200: 0.99 x 0.67 x 0.39 m, 50 kg (vendor datasheet). The board plate on top.
ROVER_SIZE = (0.99, 0.67, 0.39)
ROVER_MASS = 50.0
BOARD_THICKNESS = 0.01
DECK_TOP_M = ROVER_SIZE[2] + BOARD_THICKNESS  # 0.40 m above the ground


def _f(v) -> str:
    return " ".join(f"{float(x):.9g}" for x in np.ravel(v))


def build_mjcf(p: HexacopterParams, board_size=(3.0, 1.0), timestep: float = 0.004) -> str:
    I = np.array(p.inertia_flu)
    full = [I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]
    x0, x1 = p.skid_x_center - p.skid_half_length, p.skid_x_center + p.skid_half_length
    skids = "\n".join(
        f'      <geom name="skid_{side}" type="capsule" size="{p.skid_radius}" '
        f'fromto="{x0} {y} {p.skid_z} {x1} {y} {p.skid_z}" contype="2" conaffinity="1" rgba=".2 .2 .2 1"/>'
        for side, y in (("left", p.skid_y), ("right", -p.skid_y))
    )
    struts = []
    for side, sgn in (("left", +1), ("right", -1)):  # SDF "left_leg" is at -y; names follow FLU +y here
        ay, az = -sgn * np.sin(p.strut_roll), np.cos(p.strut_roll)  # Rx(roll) (0, 0, 1)
        cy, cz, h = sgn * p.strut_center_y, p.strut_center_z, p.strut_half_length
        a = (0.0, cy - h * ay, cz - h * az)
        b = (0.0, cy + h * ay, cz + h * az)
        struts.append(f'      <geom name="strut_{side}" type="capsule" size="{p.strut_radius}" fromto="{_f(a)} {_f(b)}" '
                      f'contype="2" conaffinity="1" rgba=".2 .2 .2 1"/>')
    skids += "\n" + "\n".join(struts)
    spawn_z = -p.gear_bottom_flu + 0.002
    bl, bw = board_size
    rl, rw, rh = ROVER_SIZE
    # solref's 10 ms contact time constant stays above MuJoCo's floor of two steps (8 ms at 250 Hz),
    # which MuJoCo would otherwise raise it to: the contacts are the same at 250 and 500 Hz.
    return f"""<mujoco model="tagland">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="{timestep}" gravity="0 0 {-p.gravity}" integrator="implicitfast" cone="elliptic"/>
  <default><geom friction="1 0.005 0.0001" solref="0.01 1"/></default>
  <worldbody>
    <geom name="ground" type="plane" size="0 0 1" contype="1" conaffinity="2" rgba=".5 .6 .4 1"/>
    <body name="vehicle" pos="0 0 {spawn_z}">
      <freejoint name="vehicle"/>
      <inertial pos="{_f(p.com_flu)}" mass="{p.mass_kg}" fullinertia="{_f(full)}"/>
      <geom name="body_box" type="box" size="{_f(p.body_box_half)}" contype="2" conaffinity="1" rgba=".3 .3 .3 1"/>
{skids}
    </body>
    <body name="rover_x">
      <joint name="rover_x" type="slide" axis="1 0 0" damping="0"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
      <body name="rover_y">
        <joint name="rover_y" type="slide" axis="0 1 0" damping="0"/>
        <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
        <body name="rover">
          <joint name="rover_yaw" type="hinge" axis="0 0 1" damping="0"/>
          <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
          <body name="deck" gravcomp="1">
            <joint name="deck_heave" type="slide" axis="0 0 1" damping="0"/>
            <joint name="deck_pitch" type="hinge" axis="0 1 0" pos="0 0 {DECK_TOP_M}" damping="0"/>
            <joint name="deck_roll" type="hinge" axis="1 0 0" pos="0 0 {DECK_TOP_M}" damping="0"/>
            <inertial pos="0 0 {rh / 2}" mass="{ROVER_MASS}" diaginertia="3 5 6"/>
            <geom name="rover_body" type="box" size="{rl / 2} {rw / 2} {rh / 2}" pos="0 0 {rh / 2}"
                  contype="1" conaffinity="2" rgba=".8 .7 .1 1"/>
            <geom name="board" type="box" size="{bl / 2} {bw / 2} {BOARD_THICKNESS / 2}"
                  pos="0 0 {rh + BOARD_THICKNESS / 2}" contype="1" conaffinity="2" rgba=".9 .9 .9 1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
"""

"""The flight core the three paths share: the autopilot interface and the setpoint -> mode rule.

The lockstep simulator (`tagland.sim.runner`), the simulator served as a MAVLink vehicle
(`tagland.sim.mavlink`) and the companion computer flying a real PX4 (`tagland.companion`) are
three clocks around it.
"""

"""Embedded simulator: MuJoCo hexacopter, rover-carried deck, rendered camera, runner."""

"""Real vehicles: the pilot flying PX4 over MAVSDK, the autopilot command interface."""

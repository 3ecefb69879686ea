"""The simulator served as a PX4-dialect MAVLink vehicle (`tagland sim --mavlink`), apart from the
physics: the link, the server, the telemetry streams, the real-time driver and the camera stream."""

"""Eyes: camera model, landing board, AprilTag detector, matrix grid, pose, overlay."""

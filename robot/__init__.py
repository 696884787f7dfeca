"""Message types, the RobotBody interface, map files and real bodies (log replay)."""

"""UR5 surface tracking and material handling (dissertation §7.2)."""

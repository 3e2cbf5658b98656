"""retarget_core: the human skeleton mapped onto the robot's joints (SPEC §2.1)."""

"""retarget_core: Maps the human skeleton onto the robot's joints (orientation matching, torso triangle, two solution tracks through the shoulder's gimbal lock)."""

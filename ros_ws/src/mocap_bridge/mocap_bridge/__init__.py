"""mocap_bridge: motion-capture files and bags in, ROS topics out, every trial to a bag."""

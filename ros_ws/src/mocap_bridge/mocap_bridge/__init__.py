"""mocap_bridge: motion-capture files and recorded bags in, the performer's JointState out."""

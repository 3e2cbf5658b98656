"""puppet_graph: what every node of the puppeteering graph shares.

The topic table (:mod:`.topics`), the ROS plumbing of a node (``ros_*`` modules: QoS, parameter
files and descriptors, start-up, the buffering stage), the frame checks on a stream
(:mod:`.joint_stream`), trial events (:mod:`.trial`), the latency budget's split
(:mod:`.latency_budget`), rosbag2 MCAP bags (:mod:`.bag`), the trial recorder (``record``) and
the node processes of a graph (:mod:`.processes`).
"""

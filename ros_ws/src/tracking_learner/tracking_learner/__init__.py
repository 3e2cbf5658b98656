"""tracking_learner: feedforward learning from one trial to the next, and how well the robot
followed (SPEC §2.4-5)."""

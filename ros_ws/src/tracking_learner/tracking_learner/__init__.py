"""tracking_learner: Feedforward torque learning across trials, trial orchestration and the paper's assessment."""

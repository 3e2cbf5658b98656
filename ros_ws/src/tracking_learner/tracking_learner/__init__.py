"""tracking_learner: feedforward learning, trial orchestration, assessment (SPEC §2.4-5, §3)."""

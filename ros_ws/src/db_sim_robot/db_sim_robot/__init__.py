"""db_sim_robot: MuJoCo simulation of the Sarcos DB humanoid upper body: PD servo plus feedforward torque."""

"""db_sim_robot: the simulated Sarcos DB upper body (MuJoCo), PD servo + feedforward torque."""

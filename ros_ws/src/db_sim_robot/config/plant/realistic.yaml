# A plant the software does not know exactly (db_sim_robot/plant.py): `learn --plant-mismatch
# realistic`, `run_trials --plant-mismatch realistic`, db_sim parameter plant_mismatch. The
# learner keeps the robot's description (its URDF's masses, its YAML's 20 ms lag).
mass_scale: [0.8, 1.2]      # each link's mass x a factor drawn in this range (seeded)
inertia_scale: [0.8, 1.2]   # each link's rotational inertia, likewise
lag_scale: 1.5              # the actuators' lag x 1.5 (the DB's 20 ms -> 30 ms)
friction_scale: 2.0         # every joint's Coulomb friction x 2
damping_scale: 1.5          # every joint's viscous damping x 1.5
seed: 1                     # the same plant every run

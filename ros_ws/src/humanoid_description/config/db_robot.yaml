# Sarcos DB upper body: what the URDF (urdf/db.urdf) cannot hold. SI units throughout.
# Read and validated by humanoid_description.robot_yaml.load_robot_config (unknown or missing keys,
# wrong types and joints without gains are errors that name the key).

timestep: 0.001      # [s] physics step = servo period (1 kHz)
actuator_lag: 0.02   # [s] first-order lag of every actuator's torque (hydraulic valve and oil
                     #     column), T du/dt = tau - u; MuJoCo actuator dynamics "filterexact"
pelvis_height: 1.0   # [m] pelvis origin above the floor (the URDF root is the world origin)

# The pose the gains below are designed at [deg] (db_sim_robot.gains; every other joint 0):
# both arms a little forward and out, elbows bent, trunk and head upright.
design_pose_deg: {L_SFE: 30.0, L_SAA: 20.0, L_EB: 60.0, R_SFE: 30.0, R_SAA: 20.0, R_EB: 60.0}

# PD servo per joint (SPEC §2.4): tau = kp (q_des - q) + kv (qd_des - qd) + tau_ff,
# kp [N·m/rad], kv [N·m·s/rad].
# Designed and checked by scripts/check_db_gains.py (run it to reprint this table) on one
# joint linearised with the others locked: I = M_ii [kg·m²] (Pinocchio CRBA) at the typical
# pose (both arms SFE 30°, SAA 20°, EB 60°, all else 0), k_g = dg_i/dq_i [N·m/rad] (gravity;
# < 0 for the upright trunk and head, which the servo must hold up), d = URDF damping, and the
# 20 ms lag: I T s³ + (I + d T) s² + (kv + d + k_g T) s + kp + k_g. The lag caps the loop near
# 25-30 rad/s, so kp ≈ 300 I. Rule: the stiffest gains with every pole's damping ratio >= 0.6
# at the typical pose and >= 0.3 at 500 random poses within the limits (SFE's worst case is
# SAA near 90°, where SFE only turns the arm about its own axis: I = 0.008). At 1 kHz the
# fastest pole (wrist, ~95 rad/s) is 0.1 rad per step: the discrete servo is well resolved.
# Columns: I (range) | lag-free w0 [rad/s], z0 | with lag: pair w [rad/s], z, real pole
# [rad/s] | worst z over the random poses.
gains:
  B_TR:  {kp: 590.0, kv: 48.0}    # I 1.80 (1.02-5.16)  | 18.1, 0.86 | 29.8, 0.60, -18.4 | 0.41
  B_TAA: {kp: 2100.0, kv: 180.0}  # I 7.18 (5.22-10.3)  | 16.5, 0.79 | 25.7, 0.59, -20.6 | 0.51
  B_TFE: {kp: 1900.0, kv: 170.0}  # I 6.69 (5.82-8.56)  | 16.2, 0.82 | 26.5, 0.61, -18.7 | 0.57
  B_HN:  {kp: 30.0, kv: 2.2}      # I 0.081 (0.074-0.081) | 17.5, 0.88 | 28.7, 0.61, -18.6 | 0.57
  B_HT:  {kp: 30.0, kv: 2.2}      # I 0.081               | 17.5, 0.88 | 28.7, 0.61, -18.5 | 0.58
  B_HR:  {kp: 11.0, kv: 0.52}     # I 0.018               | 25.0, 0.93 | 36.0, 0.60, -24.2 | 0.60
  L_SFE: {kp: 85.0, kv: 8.0}      # I 0.43 (0.008-0.60) | 14.7, 0.71 | 19.7, 0.62, -28.1 | 0.30
  L_SAA: {kp: 105.0, kv: 10.5}    # I 0.39 (0.15-0.60)  | 17.1, 0.86 | 30.0, 0.60, -18.1 | 0.39
  L_HR:  {kp: 31.0, kv: 2.2}      # I 0.085 (0.005-0.11) | 18.5, 0.86 | 29.2, 0.61, -20.1 | 0.39
  L_EB:  {kp: 36.0, kv: 2.8}      # I 0.109 (0.105-0.109) | 18.2, 0.83 | 28.7, 0.60, -20.1 | 0.56
  L_WR:  {kp: 9.0, kv: 0.13}      # I 0.0006 (-0.0013)  | 119, 1.52 | 86.0, 0.65, -95.0 | 0.40
  L_WFE: {kp: 5.2, kv: 0.11}      # I 0.0014            | 61.2, 1.24 | 63.7, 0.60, -46.1 | 0.58
  L_WAA: {kp: 4.6, kv: 0.11}      # I 0.0016            | 53.6, 1.22 | 60.8, 0.61, -38.8 | 0.59
  R_SFE: {kp: 85.0, kv: 8.0}      # mirror of the left arm
  R_SAA: {kp: 105.0, kv: 10.5}
  R_HR:  {kp: 31.0, kv: 2.2}
  R_EB:  {kp: 36.0, kv: 2.8}
  R_WR:  {kp: 9.0, kv: 0.13}
  R_WFE: {kp: 5.2, kv: 0.11}
  R_WAA: {kp: 4.6, kv: 0.11}
# Consequences, for the learner: holding the typical pose against gravity the servo sags by
# (|g_i| ± friction) / kp_i: about 0.12 rad at the elbows, 0.10 rad at SFE, 0.05 rad at WAA,
# 0.01 rad at the trunk (MuJoCo, test_description.py). A 0.1 rad elbow step settles (2 %) in
# about 0.25 s with ~1 % overshoot. Feedforward learning (SPEC §2.4) removes the sag and lag.

# The joints SPEC §2.5's error matrix sums over.
assessment_joints: [L_SFE, L_SAA, L_HR, L_EB, R_SFE, R_SAA, R_HR, R_EB]

# The joints the report plots: stages (IK, scaled, limited: the paper's Figure 3), tracking
# (desired vs executed: its Figure 4).
report_joints:
  stages: [L_SFE, L_SAA, L_EB, R_SFE]
  tracking: [L_SFE, L_SAA, L_EB]

# 3-DOF joints whose outer two axes align when the joint at `singular_index` (0, 1 or 2 in
# the chain) is at one of the `singular_at` angles [rad] (SPEC §2.1); only the sum or the
# difference of the two aligned angles is then defined. Chains: left, right or center.
singularities:
  shoulders:         # SFE → SAA → HR: at SAA = ±90° the HR axis (along the upper arm) lies on
    left: [L_SFE, L_SAA, L_HR]   # the SFE axis (y); +90° is inside the SAA range [-10°, 100°]
    right: [R_SFE, R_SAA, R_HR]
    singular_index: 1
    singular_at: [1.5707963267948966, -1.5707963267948966]   # ±90°
  trunk:             # TR (z) → TAA (x) → TFE (y): TFE's axis meets z at TAA = ±90° (limits ±15°)
    center: [B_TR, B_TAA, B_TFE]
    singular_index: 1
    singular_at: [1.5707963267948966, -1.5707963267948966]
  neck:              # HN (y) → HT (x) → HR (z): HR's axis meets y at HT = ±90° (limits ±20°)
    center: [B_HN, B_HT, B_HR]
    singular_index: 1
    singular_at: [1.5707963267948966, -1.5707963267948966]
  wrists:            # WR (forearm) → WFE → WAA: WAA's axis meets the forearm at WFE = ±90°
    left: [L_WR, L_WFE, L_WAA]   # (limits ±45°)
    right: [R_WR, R_WFE, R_WAA]
    singular_index: 1
    singular_at: [1.5707963267948966, -1.5707963267948966]

# Joint groups for the per-group settings below; every joint is in exactly one group.
joint_groups:
  trunk: [B_TR, B_TAA, B_TFE]
  neck: [B_HN, B_HT, B_HR]
  shoulder: [L_SFE, L_SAA, L_HR, R_SFE, R_SAA, R_HR]
  elbow: [L_EB, R_EB]
  wrist: [L_WR, L_WFE, L_WAA, R_WR, R_WFE, R_WAA]

# PROPOSAL for the limit_filters package: stiffness k_s [1/frame²] of the SPEC §2.3
# critically damped velocity-limiting filter (damping 2 sqrt(k_s)), quoted per frame at the
# paper's 120 Hz. 0.2 gives a natural frequency of sqrt(0.2) = 0.45 rad/frame (54 rad/s); in
# seconds its error decays with time constants 31.6 ms and 4.2 ms (poles 0.768 and 0.137 per
# 1/120 s), and limit_filters keeps those time constants at any other frame rate (SPEC §2.6).
# The discrete filter is stable only for k_s < (2 sqrt(2) - 2)² = 0.686 (checked on load);
# rates other than 120 Hz need k_s <= 0.25 (both poles >= 0: a continuous-time equivalent).
velocity_filter_k_s:
  trunk: 0.2
  neck: 0.2
  shoulder: 0.2
  elbow: 0.2
  wrist: 0.2

# Acceleration limits [rad/s²], what a URDF <limit> cannot hold, in ros2_control's words
# (its joint_limits parameters; SPEC §2.6). No DB figure is published and the paper gives
# none, so they come from the model (db.urdf) and its effort limits: over 3000 random poses
# inside the position limits (Pinocchio CRBA and gravity), the smallest acceleration a joint
# reaches alone with the torque left after gravity, (effort - |g_i|) / M_ii, and with every
# other joint able to hold against the coupling (|M_ji| a + |g_j| <= effort_j); then half of
# that, leaving the other half of the torque to the servo's feedback and the learned
# feedforward; the two sides share the smaller value; two significant digits, rounded down.
# Smallest capabilities (N·m / kg·m²): trunk TR 58, TAA 25, TFE 23; neck HN 315, HT 334,
# HR 1700; shoulder SFE 228, SAA 227, HR 697; elbow 590; wrist WR 14900, WFE 10500,
# WAA 10100 (the hand's inertia is small: its limits never bind on human motion). Checked by
# test_acceleration_limits.py; the velocity limiter enforces them, db_sim's guard counts any
# command beyond them.
joint_limits:
  B_TR:  {has_acceleration_limits: true, max_acceleration: 29.0}
  B_TAA: {has_acceleration_limits: true, max_acceleration: 12.0}
  B_TFE: {has_acceleration_limits: true, max_acceleration: 11.0}
  B_HN:  {has_acceleration_limits: true, max_acceleration: 150.0}
  B_HT:  {has_acceleration_limits: true, max_acceleration: 160.0}
  B_HR:  {has_acceleration_limits: true, max_acceleration: 850.0}
  L_SFE: {has_acceleration_limits: true, max_acceleration: 110.0}
  L_SAA: {has_acceleration_limits: true, max_acceleration: 110.0}
  L_HR:  {has_acceleration_limits: true, max_acceleration: 340.0}
  L_EB:  {has_acceleration_limits: true, max_acceleration: 290.0}
  L_WR:  {has_acceleration_limits: true, max_acceleration: 7400.0}
  L_WFE: {has_acceleration_limits: true, max_acceleration: 5200.0}
  L_WAA: {has_acceleration_limits: true, max_acceleration: 5000.0}
  R_SFE: {has_acceleration_limits: true, max_acceleration: 110.0}
  R_SAA: {has_acceleration_limits: true, max_acceleration: 110.0}
  R_HR:  {has_acceleration_limits: true, max_acceleration: 340.0}
  R_EB:  {has_acceleration_limits: true, max_acceleration: 290.0}
  R_WR:  {has_acceleration_limits: true, max_acceleration: 7400.0}
  R_WFE: {has_acceleration_limits: true, max_acceleration: 5200.0}
  R_WAA: {has_acceleration_limits: true, max_acceleration: 5000.0}

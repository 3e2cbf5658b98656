"""The filmstrip (Figure 6): the performer's skeleton (Pinocchio forward kinematics) above the
robot at the executed pose (MuJoCo, rendered offscreen), one picture every 0.33 s.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import numpy.typing as npt
from matplotlib.figure import Figure

from humanoid_description.files import DEFAULT_ROBOT

from .bags import HUMAN_DESCRIPTION, TrialRun
from .common import FloatArray, ReportError, UInt8Array, _offscreen_gl
from .figures import _save

FILMSTRIP_PERIOD_S = 0.33
FILMSTRIP_COLUMNS = 8
RENDER_WIDTH, RENDER_HEIGHT = 320, 240


# --- the filmstrip: performer skeleton and rendered robot ------------------------------------
def _mirror_names(name: str) -> list[str]:
    out = []
    for left, right in (('left', 'right'), ('Left', 'Right'), ('L_', 'R_'), ('l', 'r')):
        if name.startswith(left):
            out.append(right + name[len(left) :])
    return out


def skeleton_segments(
    urdf: str, names: Sequence[str], poses: npt.ArrayLike
) -> tuple[list[FloatArray], FloatArray]:
    """The performer's bones at each pose, by forward kinematics of its URDF (Pinocchio).

    Args:
        urdf: the performer's URDF text.
        names: joint names of the columns of ``poses`` (as in the model).
        poses: ``(K, len(names))`` joint values.

    Returns:
        Per pose, ``(S, 2, 3)`` segments between each frame and its parent frame [m]
        (zero-length ones left out), and the performer's left direction (unit, horizontal)
        at the first pose: mean of left − right over mirrored joints (``l…``/``r…``,
        ``Left…``/``Right…``), world +y if none.

    Raises:
        ReportError: Pinocchio cannot read the URDF.
    """
    import pinocchio as pin

    try:
        model = pin.buildModelFromXML(urdf)
    except (RuntimeError, ValueError) as err:
        raise ReportError(f'performer URDF: Pinocchio cannot read it: {err}') from None
    data = model.createData()
    q_names = [n for n in names if model.existJointName(n)]
    columns = [list(names).index(n) for n in q_names]
    joint_ids = [model.getJointId(n) for n in q_names]
    values = np.asarray(poses, dtype=np.float64)
    # bones: frame to parent frame, except those hanging off the world or a translation
    # (the root's offset from the world origin is no bone)
    translation = {
        j
        for j in range(model.njoints)
        if j == 0 or model.joints[j].shortname().startswith('JointModelP')
    }
    parents = [
        (f, model.frames[f].parentFrame)
        for f in range(1, model.nframes)
        if model.frames[model.frames[f].parentFrame].parentJoint not in translation
    ]
    segments: list[FloatArray] = []
    left = np.array([0.0, 1.0, 0.0])
    for k, pose in enumerate(values):
        q = pin.neutral(model)
        for c, jid in zip(columns, joint_ids, strict=True):
            joint = model.joints[jid]
            if joint.nq == 1:
                q[joint.idx_q] = pose[c]
            elif joint.nq == 2:  # continuous: cos, sin
                q[joint.idx_q : joint.idx_q + 2] = (math.cos(pose[c]), math.sin(pose[c]))
        pin.framesForwardKinematics(model, data, q)
        points = np.array([data.oMf[f].translation for f in range(model.nframes)])
        pairs = [(f, p) for f, p in parents if np.linalg.norm(points[f] - points[p]) > 1e-6]
        segments.append(
            np.array([[points[p], points[f]] for f, p in pairs], dtype=np.float64).reshape(
                -1, 2, 3
            )
        )
        if k == 0:
            joint_at = {
                str(model.names[i]): np.asarray(data.oMi[i].translation)
                for i in range(1, model.njoints)
            }
            diffs = [
                joint_at[n] - joint_at[m]
                for n in joint_at
                for m in _mirror_names(n)
                if m in joint_at
            ]
            if diffs:
                mean = np.mean(diffs, axis=0)
                mean[2] = 0.0
                if np.linalg.norm(mean) > 1e-9:
                    left = mean / np.linalg.norm(mean)
    return segments, left


def render_robot(
    poses: npt.ArrayLike,
    joints: Sequence[str],
    width: int = RENDER_WIDTH,
    height: int = RENDER_HEIGHT,
    robot: str = DEFAULT_ROBOT,
) -> list[UInt8Array]:
    """The robot (by name) at each pose, rendered by MuJoCo offscreen (its simulated model,
    so the G1 from its meshes), seen from the front.

    Args:
        poses: ``(K, len(joints))`` joint angles [rad].
        joints: the robot joints of the columns (others stay at 0).
        width: image width [px].
        height: image height [px].

    Returns:
        ``K`` RGB images ``(height, width, 3)``.
    """
    _offscreen_gl()
    import mujoco

    from humanoid_description.files import description_path
    from humanoid_description.models import mujoco_joint_addresses, mujoco_model
    from humanoid_description.robot_yaml import robot_config

    model = mujoco_model(description_path(robot), robot_config(robot))
    model.vis.headlight.ambient[:] = (0.45, 0.45, 0.45)
    model.vis.headlight.diffuse[:] = (0.75, 0.75, 0.75)
    model.vis.headlight.specular[:] = (0.2, 0.2, 0.2)
    model.vis.global_.offwidth = max(int(model.vis.global_.offwidth), width)
    model.vis.global_.offheight = max(int(model.vis.global_.offheight), height)
    data = mujoco.MjData(model)
    qpos, _, _ = mujoco_joint_addresses(model, joints)
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = (0.0, 0.0, 0.35)
    camera.distance = 2.4
    camera.azimuth = 180.0  # from +x (the robot's front) towards -x
    camera.elevation = -8.0
    images: list[UInt8Array] = []
    renderer = mujoco.Renderer(model, height, width)
    try:
        for pose in np.asarray(poses, dtype=np.float64):
            data.qpos[qpos] = pose
            mujoco.mj_kinematics(model, data)
            renderer.update_scene(data, camera=camera)
            images.append(np.asarray(renderer.render(), dtype=np.uint8).copy())
    finally:
        renderer.close()
    return images


def filmstrip_frames(trial: TrialRun, period_s: float = FILMSTRIP_PERIOD_S) -> list[int]:
    """Frame indices every ``period_s`` from the first frame."""
    t = trial.t
    out: list[int] = []
    k = 0
    while k * period_s <= t[-1] + 1e-9:
        index = int(np.argmin(np.abs(t - k * period_s)))
        if not out or index != out[-1]:
            out.append(index)
        k += 1
    return out


def plot_filmstrip(trial: TrialRun, path: Path, robot: str = DEFAULT_ROBOT) -> Path:
    """Every 0.33 s: the performer's skeleton above the robot at the executed pose (Fig. 6).

    Raises:
        ReportError: the bag has no performer URDF.
    """
    if trial.human_description is None:
        raise ReportError(f'{trial.bag}: no messages on {HUMAN_DESCRIPTION}')
    frames = filmstrip_frames(trial)
    segments, left = skeleton_segments(
        trial.human_description, trial.human_joints, trial.human[frames]
    )
    try:
        images: list[UInt8Array] | None = render_robot(
            trial.executed[frames], trial.joints, robot=robot
        )
        failure = ''
    except Exception as err:  # no OpenGL: keep the skeletons, say why the robot is missing
        warnings.warn(f'filmstrip: cannot render the robot: {err}', stacklevel=2)
        images, failure = None, str(err)
    # front view: screen x = the performer's left (seen from the front: the viewer's right)
    flat = np.concatenate([s.reshape(-1, 3) for s in segments if len(s)] or [np.zeros((1, 3))])
    horizontal = flat @ left
    lo = np.array([horizontal.min(), flat[:, 2].min()])
    hi = np.array([horizontal.max(), flat[:, 2].max()])
    center, half = (lo + hi) / 2, max(float((hi - lo).max()) / 2 * 1.08, 0.1)
    columns = min(FILMSTRIP_COLUMNS, len(frames))
    strips = math.ceil(len(frames) / columns)
    fig = Figure(figsize=(max(2.4 * columns, 6.0), 4.2 * strips + 0.8))
    grid = fig.add_gridspec(
        2 * strips,
        columns,
        hspace=0.1,
        wspace=0.04,
        left=0.02,
        right=0.98,
        bottom=0.02,
        top=1.0 - 0.8 / (4.2 * strips + 0.8),
    )
    t = trial.t
    for n, index in enumerate(frames):
        strip, col = divmod(n, columns)
        ax = fig.add_subplot(grid[2 * strip, col])
        for a, b in segments[n]:
            ax.plot([a @ left, b @ left], [a[2], b[2]], color='tab:blue', lw=1.8)
        ax.set_xlim(center[0] - half, center[0] + half)
        ax.set_ylim(center[1] - half, center[1] + half)
        ax.set_aspect('equal')
        ax.set_title(f'{t[index]:.2f} s', fontsize=8)
        ax.axis('off')
        ax = fig.add_subplot(grid[2 * strip + 1, col])
        if images is not None:
            ax.imshow(images[n])
        else:
            ax.text(0.5, 0.5, 'robot not rendered', ha='center', va='center', fontsize=7)
        ax.axis('off')
    fig.suptitle(
        f'{trial.label}\nperformer (top) and robot as executed, iteration {trial.iteration}'
        + (f' (render failed: {failure[:60]})' if failure else ''),
        fontsize=8,
    )
    return _save(fig, path)

"""Read a C3D marker file into the motion model: markers, gaps, segment frames, joint angles.

The file format is read by `ezc3d <https://github.com/pyomeca/ezc3d>`_; this module adds what
a marker file does not hold: which points are markers, where markers are missing, segment
frames built from the markers, a skeleton fitted to them and joint-angle channel values.

Markers
    Labels ``Subject:NAME`` lose their subject prefix (``Bastian:LFHD`` -> ``LFHD``). Points
    labelled ``*12`` (unlabelled) and model outputs stored as points (the names listed in
    ``POINT:ANGLES``, ``FORCES``, ``MOMENTS``, ``POWERS``, ``MODELED_MARKERS`` or any group named
    in ``POINT:TYPE_GROUPS``, and Plug-in Gait segment axes ``PELO PELA PELL PELP`` ... i.e. any
    4-letter stem with all of ``O A L P``) are ignored; every other labelled point is kept in
    ``Motion.markers`` [m]. Two marker sets are recognised (:data:`MARKER_SETS`): the Vicon/CMU
    41-marker set of HDM05 and CMU (pelvis ``LFWT RFWT LBWT RBWT``) and Vicon Plug-in Gait
    (pelvis ``LASI RASI LPSI RPSI``); their upper-body markers are the same.

Gaps
    A marker is missing on a frame when its residual is negative (C3D's "invalid"), its
    coordinates are all exactly zero, or any is NaN/inf. Gaps of at most
    ``round(max_gap_s · rate)`` frames with valid frames on both sides are filled by a cubic
    spline through the valid samples around the gap (on the markers here, C2 splines fill a
    6-frame gap with a median error of 0.3 mm, 2.5 times smaller than PCHIP's). Longer gaps,
    and gaps touching the first or last frame (there is nothing to interpolate from on one
    side; holding the nearest sample would invent a standing-still marker), are left NaN and
    reported ``filled=False``. Every gap is in ``Motion.gaps``.

Segment frames
    Built per frame from the (filled) markers, in the z-up world frame of the file [m]. Every
    segment frame has **x forward, y left, z up in the anatomical standing pose** (arms hanging,
    palms forward), like ROS's base frames, so all joint angles are zero in that pose; the limb
    segments therefore point along their **-z** axis, from the proximal to the distal joint::

        every segment, standing           left arm from the front: x towards you, and the
                                          subject's left (y) on your right
              z (up)
              |   y (left)                   z        o xSHO  upper-arm origin
              |  /                           ^        |
              | /                            |        o xELB  forearm origin, upper-arm tip
              |/                             +--> y   |
              +------> x (forward)                    o W     hand origin, forearm tip
                                                      |       W = (xWRA + xWRB)/2
                                                      o xFIN  hand tip

    * **pelvis** (root): origin = centroid of the four pelvis markers (``LFWT RFWT LBWT RBWT``
      or ``LASI RASI LPSI RPSI``); y = left pair mean - right pair mean; x = front pair mean -
      back pair mean, made orthogonal to y; z = x × y. Tip: the thorax origin.
    * **thorax**: origin = (T10 + STRN)/2 (lower thorax); z = (C7 + CLAV)/2 - origin (up);
      x = (CLAV + STRN)/2 - (C7 + T10)/2 (back to front) orthogonal to z; y = z × x.
      Tip: the neck, (C7 + CLAV)/2.
    * **head**: origin = centroid of LFHD RFHD LBHD RBHD; y = left - right markers; x = front -
      back markers orthogonal to y; z = x × y. Tip: the forehead, (LFHD + RFHD)/2.
    * **upper arm**: origin = shoulder ~ xSHO; z = xSHO - xELB (elbow to shoulder); y = normal
      of the plane shoulder-elbow-wrist (z × forearm direction: the elbow flexion axis, pointing
      left for both arms). That plane is undefined when the elbow is straight, so below 15
      degrees of elbow angle (:data:`ELBOW_PLANE_BLEND`) y turns smoothly towards the
      forearm's wrist-bar axis (see below), reaching it at 5 degrees: then the upper arm's roll
      about its length follows the forearm's pronation. x = y × z. Tip: the elbow.
    * **forearm**: origin = elbow ~ xELB; z = xELB - W (wrist centre to elbow) with
      W = (xWRA + xWRB)/2; y = the wrist bar, ulnar to radial (``LWRA - LWRB`` on the left,
      ``RWRB - RWRA`` on the right: lateral in the anatomical pose, i.e. left), orthogonal to z;
      x = y × z. Tip: the wrist centre W.
    * **hand**: origin = W; z = W - xFIN; y = the wrist bar as for the forearm, orthogonal to z;
      x = y × z. Tip: xFIN.

    Joint centres are **estimates from surface markers**: the shoulder is the acromion marker
    (the glenohumeral centre is some 5 cm below it), the elbow is the lateral epicondyle marker
    and the wrist is the middle of the wrist bar; no subject measurements are used.

Skeleton and values
    Segments ``pelvis -> thorax -> head`` and ``thorax -> x_upperarm -> x_forearm -> x_hand``.
    Rest rotations are identity; ``offsets`` are the medians over valid frames of each child's
    origin in its parent's frame (the root's offset is zero: its translation channels hold its
    world position); ``ends`` are the medians of the tips in the segment frame. Channels: the
    pelvis ``tx ty tz rz ry rx``, every other segment ``rz ry rx`` (intrinsic Z-Y'-X'', scipy
    ``'ZYX'``), the rotation relative to the parent. Angles are made continuous over time
    (unwrapped, and through the Z-Y-X singularity by switching to the equivalent triple
    ``(a + pi, pi - b, c + pi)`` when that one is nearer the previous frame). So
    :func:`~mocap_bridge.motion.forward_kinematics` of ``values`` reproduces ``rotations``
    exactly and ``positions`` approximately (the joint centres move a little in the parent frame).

    A segment whose markers are missing (in an unfilled gap) on a frame has NaN pose there; its
    channel values are NaN on frames where it or its parent has no pose (give
    ``forward_kinematics`` the rows without NaN: scipy refuses NaN rotations).

Errors
    :class:`~mocap_bridge.errors.MocapParseError` (``<file>:<where>: <what>``) for a file that is
    not C3D, truncated, corrupt, has no frames, a non-positive rate or unknown units; its
    subclass :class:`~mocap_bridge.errors.MarkerGapError` when a marker that a segment needs is
    absent or missing on every frame. ezc3d 1.7.2 crashes the process (segfault) on some corrupt
    parameter sections, and on a truncated file it silently returns the complete frames and
    rewrites its header fields to match. So before ezc3d sees the file, the header and the
    parameter records' structure are checked here (:func:`.layout._parameter_problem`);
    afterwards the frame, point and analog-sample counts ezc3d found are checked against the
    file's header.

Import from here; the modules, in the order a file goes through them:

* :mod:`~mocap_bridge.c3d.markers` — the marker sets, the segments they define, channels and
  units.
* :mod:`~mocap_bridge.c3d.layout` — the structure checks before ezc3d, and the load.
* :mod:`~mocap_bridge.c3d.pools` — points sorted by label, the marker set chosen.
* :mod:`~mocap_bridge.c3d.gaps` — marker gaps found and the short ones filled.
* :mod:`~mocap_bridge.c3d.frames` — segment frames from marker triples.
* :mod:`~mocap_bridge.c3d.fit` — the skeleton and its channel values.
* :mod:`~mocap_bridge.c3d.reader` — :func:`read_c3d`, the steps above in order.
"""

from .markers import MARKER_SETS, SEGMENTS, MarkerSet, segment_markers
from .reader import read_c3d

__all__ = ['MARKER_SETS', 'SEGMENTS', 'MarkerSet', 'read_c3d', 'segment_markers']

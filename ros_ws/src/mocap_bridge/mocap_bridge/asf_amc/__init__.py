"""Acclaim ASF skeletons and AMC motions (CMU, HDM05): read into the motion model.

ASF → :class:`~mocap_bridge.motion.Skeleton` (lengths in metres, angles in radians; ASF world
axes, y up, mapped to z up by ``Skeleton.world_rotation`` =
:data:`~mocap_bridge.motion.Y_UP_TO_Z_UP`):

* Units: ``:units length f`` means file lengths are inches × ``f`` (CMU and HDM05 write
  ``length 0.45``), so metres = value / f × 0.0254; ``angle deg|rad`` is the unit of ``axis``,
  ``orientation`` and ``limits`` (degrees when absent).
* A bone's frame is its ``axis a b c XYZ`` rotation ``C`` (absolute, in ASF world axes). The
  letters give the order in which the angles apply about fixed axes, first letter first:
  ``XYZ`` is ``C = Rz(c)·Ry(b)·Rx(a)``. In the model the bone's rest rotation is
  ``C_parent⁻¹·C``, so at rest every segment frame is its ``C`` in world.
* A bone starts at the end of its parent bone: offset = ``C_parent⁻¹·direction_parent·
  length_parent``; the root's children start at the root (offset 0), the root at ``position``
  (ASF world axes). The bone's tip (``ends``) is ``C⁻¹·direction·length``.
* Degrees of freedom: the AMC gives a bone's ``dof`` values in the listed order; a rotation
  ``dof rx ry rz`` is ``M = Rz·Ry·Rx`` (x applied first about fixed axes), i.e. the intrinsic
  channel chain ``rz, ry, rx``: rotation channels are the reversed ``dof`` order. Translation
  dofs (``tx ty tz``) come first in the chain, along the bone's ``C`` axes [m]. The stretch dof
  ``l`` has no counterpart in the model: its values are read and checked, then dropped (listed
  in ``Motion.info['ignored_dofs']``). Bones without dofs are fixed segments.
* The root: ``order TX TY TZ RX RY RZ`` becomes channels ``tx, ty, tz, rz, ry, rx``; its rest
  rotation is the ``orientation`` (angles in the root ``axis`` order). The AMC root position is
  absolute in ASF world, so the translation values are ``C_root⁻¹·(t − position)`` [m] (zero
  values are the rest pose at ``position``).

These conventions were checked against the marker data (C3D) of the same HDM05 takes
(``HDM_bd_rotateArmsBothBackward1Reps_001`` and ``parser_sample/HDM_dg_06-03_03``), see
``test_conventions_agree_with_the_markers``. Median angles over all frames between a segment's
direction and its marker vector: humerus vs. shoulder→elbow 7–15°, radius vs. elbow→wrist
3–10°, tibia vs. knee→ankle 3–11°; the root follows the pelvis-marker centroid with a
per-axis spread under 7 mm. The alternatives are clearly worse (not reversing the dof order:
humerus/radius/tibia ≈ 30°; intrinsic ``axis`` angles: arms 55–68°). The Vicon (C3D) lab
frame of these takes is the model's world itself (the C3D's (x, y, z) is the ASF's (z, x, y),
which is what ``Y_UP_TO_Z_UP`` does).

AMC: ``:FULLY-SPECIFIED``; ``:DEGREES`` (or ``:RADIANS``; radians when neither is given); then per
frame a frame-number line and one line per bone with dofs, in any order. The frame rate is not
stored: it is taken from a ``_<rate>`` suffix of the file name (HDM05 ``…_001_120.amc``), else
120 Hz (CMU); ``Motion.info['rate_source']`` says which.

Import from here. The modules:

* :mod:`~mocap_bridge.asf_amc.asf_sections` — the ASF read line by line, each section's lines
  checked and collected.
* :mod:`~mocap_bridge.asf_amc.asf` — the ASF types and :func:`read_asf`: units, tree, bones,
  the model skeleton.
* :mod:`~mocap_bridge.asf_amc.file_names` — the AMC's frame rate and ASF from its file name
  (:func:`find_asf`).
* :mod:`~mocap_bridge.asf_amc.amc` — :func:`read_amc`: the header keywords, the frames, the
  channel values.
"""

from .amc import read_amc
from .asf import CMU_BVH_NAMES, AsfBone, AsfSkeleton, read_asf
from .file_names import find_asf

__all__ = ['CMU_BVH_NAMES', 'AsfBone', 'AsfSkeleton', 'find_asf', 'read_amc', 'read_asf']

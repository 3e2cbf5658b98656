"""BVH (Biovision hierarchy) motion files: read into the motion model, and write.

Mapping onto :mod:`mocap_bridge.motion`:

* Segments are the ``ROOT`` and ``JOINT`` entries, in file order (parents first); their names
  are the BVH joint names. ``End Site`` entries are not segments: they give the tip
  (``Skeleton.ends``) of the joint that holds them.
* BVH joint frames are aligned with their parent at rest, so every rest rotation is the
  identity and ``offsets`` is the ``OFFSET`` line (scaled to metres).
* Rotation channels keep the file's order: ``Zrotation Xrotation Yrotation`` becomes the
  intrinsic chain ``rz, rx, ry`` (degrees in the file, radians in the model).
* Position channels *replace* the ``OFFSET`` (this is how every BVH exporter that writes
  6-channel joints means them, e.g. Bandai-Namco, and it is the usual reading of the root's
  position). They are stored as translations relative to the ``OFFSET``: value =
  (position channel − OFFSET component) [m], so that all-zero values are the rest pose,
  for the root as for any other joint. Position channels are put first in the segment's
  chain (in the file's order among themselves), whatever their place on the ``CHANNELS`` line:
  a BVH position is a translation in the parent's frame, never in the rotated frame.
* The tip of a joint is its ``End Site`` offset if it has one. Otherwise, with one child
  joint, it is that child's offset; with several children, it is the offset of the first
  child whose name has no left/right marker (``Left``/``Right`` words, ``L``/``R`` before a
  capital as in ``LHipJoint``, or ``_L``/``.R``-style suffixes and prefixes) — the child that
  continues the chain, such as ``Spine`` among ``Spine``, ``UpperLeg_L``, ``UpperLeg_R`` —
  else the first child. A joint without children or end site has its tip at its origin.
* The world is y up: ``Skeleton.world_rotation`` is :data:`~mocap_bridge.motion.Y_UP_TO_Z_UP`.

Units: BVH does not state a length unit. Unless ``length_unit`` is given, it is inferred from
the size of the rest skeleton: the largest extent of its rest pose (the joint origins other
than the root's own, which is often a ground-level reference node, and the end sites; for a
T-pose this is the height or the arm span). The unit is the one of metre, centimetre,
millimetre, inch, and CMU ASF unit (inch × 0.45, used by the cgspeed CMU conversions) that
makes this size closest (by ratio) to 1.7 m. ``Motion.info`` records ``length_unit_m`` and, in
``units``, how it was decided.

Frame rate: ``rate_hz = 1 / Frame Time``, rounded to the nearest integer when within 1e-3
(relative) of it, since files store the frame time to a few digits only (Bandai-Namco's
``0.0333333`` gives 30.0 Hz).

Import from here. The modules:

* :mod:`~mocap_bridge.bvh.hierarchy` — the ``HIERARCHY`` section parsed.
* :mod:`~mocap_bridge.bvh.frames` — the ``MOTION`` section: frame count, frame time, values.
* :mod:`~mocap_bridge.bvh.reader` — :func:`read_bvh` and :func:`infer_length_unit`.
* :mod:`~mocap_bridge.bvh.writer` — :func:`write_bvh`.
"""

from .reader import infer_length_unit, read_bvh
from .writer import write_bvh

__all__ = ['infer_length_unit', 'read_bvh', 'write_bvh']

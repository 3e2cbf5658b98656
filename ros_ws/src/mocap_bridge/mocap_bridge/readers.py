"""One entry point for every motion file format: pick the reader by the file's extension."""

from __future__ import annotations

from pathlib import Path

from .errors import MocapParseError
from .motion import Motion

FORMATS = {'.bvh': 'bvh', '.amc': 'amc', '.c3d': 'c3d'}


def motion_format(path: str | Path) -> str:
    """The format name of a motion file from its extension (case-insensitive)."""
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        known = ', '.join(sorted(FORMATS))
        raise MocapParseError(path, 'name', f'unknown motion file extension {suffix!r}: {known}')
    return FORMATS[suffix]


def read_motion(
    path: str | Path,
    *,
    asf: str | Path | None = None,
    length_unit: float | None = None,
    max_gap_s: float = 0.1,
) -> Motion:
    """Read a BVH, ASF/AMC or C3D file into the motion model.

    Args:
        path: the motion file.
        asf: the skeleton of an AMC file; when None it is looked up by the file name's
            subject prefix (:func:`mocap_bridge.asf_amc.find_asf`).
        length_unit: BVH only: metres per file unit (None: inferred from the skeleton size).
        max_gap_s: C3D only: longest marker gap filled by interpolation [s].

    Raises:
        MocapParseError: the file is missing or malformed (the message names file and place).
    """
    fmt = motion_format(path)
    if not Path(path).is_file():
        raise MocapParseError(path, 'file', 'no such file')
    if fmt == 'bvh':
        from .bvh import read_bvh

        return read_bvh(path, length_unit=length_unit)
    if fmt == 'amc':
        from .asf_amc import read_amc

        return read_amc(path, asf)
    from .c3d import read_c3d

    return read_c3d(path, max_gap_s=max_gap_s)

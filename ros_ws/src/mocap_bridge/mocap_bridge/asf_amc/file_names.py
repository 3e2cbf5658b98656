"""The AMC file name: its frame rate (a ``_<rate>`` suffix) and its ASF skeleton (by subject
prefix)."""

from __future__ import annotations

import re
from pathlib import Path

from mocap_bridge.errors import MocapParseError

#: Frame rate [Hz] of AMC files whose name does not say it (the CMU database's rate).
DEFAULT_AMC_RATE_HZ = 120.0
#: Rates accepted from a ``_<rate>`` file-name suffix [Hz].
_NAMED_RATES = (24, 25, 30, 48, 50, 60, 100, 120, 180, 200, 240, 250, 300, 360, 480, 500, 1000)


def _rate_from_name(path: Path) -> tuple[float, str]:
    """Frame rate [Hz] from a ``_<rate>`` file-name suffix, else the CMU default."""
    stem = path.stem
    match = re.search(r'_([1-9]\d*)$', stem)
    cmu_like = re.fullmatch(r'\d+_\d+', stem) is not None
    if match and not cmu_like and int(match.group(1)) in _NAMED_RATES:
        return float(match.group(1)), f"file name suffix '_{match.group(1)}'"
    return DEFAULT_AMC_RATE_HZ, f'default {DEFAULT_AMC_RATE_HZ:g} Hz (CMU): no rate in the name'


def find_asf(amc_path: str | Path) -> Path:
    """Find the ASF skeleton of an AMC file by the subject prefix of its name.

    Candidates are the file name's ``_``-separated prefixes, longest first (``26_03.amc`` →
    ``26_03.asf``, ``26.asf``; ``HDM_bd_walk_001_120.amc`` → … ``HDM_bd.asf``, ``HDM.asf``),
    extension in any case. Searched in the AMC's folder and each parent up to the filesystem
    root, in each folder itself and then its ``asf/`` subfolder; the first match wins.

    Args:
        amc_path: the ``.amc`` file.

    Returns:
        The ASF file.

    Raises:
        MocapParseError: no candidate found (the message says where it looked).
    """
    amc_path = Path(amc_path)
    tokens = amc_path.stem.split('_')
    wanted = ['_'.join(tokens[:k]).lower() + '.asf' for k in range(len(tokens), 0, -1)]
    folder = amc_path.resolve().parent
    searched: list[Path] = []
    for base in (folder, *folder.parents):
        for where in (base, base / 'asf'):
            searched.append(where)
            try:
                if not where.is_dir():
                    continue
                found = {p.name.lower(): p for p in where.iterdir() if p.is_file()}
            except OSError:
                continue
            for name in wanted:
                if name in found:
                    return found[name]
    raise MocapParseError(
        amc_path,
        'file name',
        f'expected an ASF skeleton named {" or ".join(wanted)} '
        f'(any case); looked in {folder} and every parent folder up to {folder.anchor}, each '
        f'with its asf/ subfolder ({len(searched)} folders); none found: give the skeleton '
        "with '--asf <file.asf>'",
    )

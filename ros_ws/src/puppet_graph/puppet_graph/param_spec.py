"""What a node's parameter is: its meaning and unit, its range, whether it may change live.

Every node's parameters are the fields of a frozen dataclass whose docstring lists them in a
Google-style ``Attributes:`` section, units in brackets (``idle_timeout_s: flush the buffer
after this long without input [s]``). :func:`field_docs` reads that section, so the text a
reader finds in the code is the text ``ros2 param describe`` shows (``ros_io`` puts it in each
parameter's ``ParameterDescriptor``): one place for it, not a second copy that drifts.

A numeric field declares its :class:`Range` (and a field that may change while the node runs,
``live``) in the field itself (:func:`ranged`); the class checks its ranges with
:func:`check_ranges`, and ``ros_io`` puts the same range in the descriptor, so the value a node
refuses and the range ``ros2 param describe`` shows are one statement.
"""

from __future__ import annotations

import inspect
import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from typing import Any

#: ``name: text`` at the start of an entry of the section (one level of indent deeper).
_ENTRY = re.compile(r'^(\w+)(?: \([^)]*\))?: (.*)$')
#: The unit of a parameter: the first ``[...]`` of its text (``[s]``, ``[rad/s²]``, ``[Hz]``).
_UNIT = re.compile(r'\[([^\[\]]+)\]')


def field_docs(cls: type) -> dict[str, str]:
    """Field name → its text in ``cls``'s ``Attributes:`` section, joined into one line.

    The classes of ``cls``'s MRO are read too, the nearest first, then those a ``DOCS_FROM``
    class attribute names (the core options class a node's parameters wrap, whose docstring
    documents the fields it shares); a field documented nowhere is absent.
    """
    out: dict[str, str] = {}
    for klass in (*inspect.getmro(cls), *getattr(cls, 'DOCS_FROM', ())):
        for name, text in _attributes(inspect.getdoc(klass) or '').items():
            out.setdefault(name, text)
    return out


def field_unit(text: str) -> str:
    """The unit in a field's text (``'s'`` for ``'… [s]'``), or ``''``."""
    match = _UNIT.search(text)
    return match.group(1) if match else ''


def _attributes(doc: str) -> dict[str, str]:
    lines = doc.splitlines()
    try:
        start = next(i for i, line in enumerate(lines) if line.strip() == 'Attributes:')
    except StopIteration:
        return {}
    base = len(lines[start]) - len(lines[start].lstrip())
    out: dict[str, str] = {}
    current: str | None = None
    entry_indent = 0
    for line in lines[start + 1 :]:
        if not line.strip():
            continue
        indent = len(line) - len(line.lstrip())
        if indent <= base:  # the next section
            break
        match = _ENTRY.match(line.strip())
        if match and (current is None or indent <= entry_indent):
            current, entry_indent = match.group(1), indent
            out[current] = match.group(2).strip()
        elif current is not None:
            out[current] += ' ' + line.strip()
    return out


# --- ranges and live parameters ---------------------------------------------------------------
#: dataclasses field metadata keys.
RANGE, LIVE = 'range', 'live'


@dataclass(frozen=True)
class Range:
    """The values a numeric parameter may take: ``low ≤ value ≤ high``, either end open
    (``<``); NaN is never inside. ``high = inf`` (open) means any finite value above ``low``.
    ``special`` is one more value with its own meaning, outside the interval (``-1`` for
    "this stage's share of the budget").
    """

    low: float = -math.inf
    high: float = math.inf
    low_open: bool = False
    high_open: bool = True
    special: tuple[float, str] | None = None

    @property
    def envelope(self) -> tuple[float, float]:
        """The least closed interval holding every allowed value (``special`` included)."""
        if self.special is None:
            return self.low, self.high
        return min(self.low, self.special[0]), max(self.high, self.special[0])

    def __contains__(self, value: object) -> bool:
        if not isinstance(value, int | float) or isinstance(value, bool):
            return False
        if self.special is not None and value == self.special[0]:
            return True
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return above and below  # NaN fails both

    def text(self, name: str, unit: str = '') -> str:
        """``'0 < gain < 2'``, ``'0 < rate_hz <= 10000 [Hz]'``, or for a range open above
        ``'a finite number >= 0'``, as the refusals and ``ros2 param describe`` say it."""
        if math.isinf(self.high) and self.high_open:
            return f'a finite number {">" if self.low_open else ">="} {self.low:g}'
        low = f'{self.low:g} {"<" if self.low_open else "<="} ' if self.low > -math.inf else ''
        tail = f' [{unit}]' if unit else ''
        return f'{low}{name} {"<" if self.high_open else "<="} {self.high:g}{tail}'

    def describe(self, name: str) -> str:
        """The range as ``ros2 param describe`` shows it (the special value first, if any)."""
        first = f'{self.special[0]:g} ({self.special[1]}) or ' if self.special else ''
        return first + self.text(name)

    def refusal(self, name: str, value: object, unit: str = '') -> str:
        """``'<name>: expected <range>, got <value>'`` (the special value first, if any)."""
        first = f'{self.special[0]:g} {self.special[1]}; otherwise ' if self.special else ''
        return f'{name}: {first}expected {self.text(name, unit)}, got {value}'


def ranged(
    default: Any,
    low: float = -math.inf,
    high: float = math.inf,
    *,
    low_open: bool = False,
    high_open: bool | None = None,
    special: tuple[float, str] | None = None,
    live: bool = False,
) -> Any:
    """A dataclass field with a :class:`Range` (``high_open`` defaults to True for an
    infinite ``high``, False for a finite one) and whether it may change while the node runs
    (``live``); the class's ``__post_init__`` checks it with :func:`check_ranges`."""
    if high_open is None:
        high_open = math.isinf(high)
    bounds = Range(low, high, low_open, high_open, special)
    return field(default=default, metadata={RANGE: bounds, LIVE: live})


def option_field(cls: Any, name: str) -> Any:
    """A field like ``cls``'s field ``name`` (default, range, live): for a node's parameters
    that wrap a core options class, so its range is stated once."""
    found = {f.name: f for f in fields(cls)}[name]
    return field(default=found.default, metadata=found.metadata)


def live_fields(cls: Any) -> frozenset[str]:
    """The fields of dataclass ``cls`` that may change while the node runs."""
    return frozenset(f.name for f in fields(cls) if f.metadata.get(LIVE))


def check_ranges(obj: Any, error: Callable[[str], Exception]) -> None:
    """Raise ``error(message)`` for the first field of ``obj`` outside its :class:`Range`:
    ``'<name>: expected <range> [unit], got <value>'`` (the unit from the class's docstring).
    """
    for f in fields(obj):
        bounds = f.metadata.get(RANGE)
        value = getattr(obj, f.name)
        if bounds is not None and value not in bounds:  # the docstring is read only then
            unit = field_unit(field_docs(type(obj)).get(f.name, ''))
            raise error(bounds.refusal(f.name, value, unit))

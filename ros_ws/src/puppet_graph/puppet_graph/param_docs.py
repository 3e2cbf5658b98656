"""What a node's parameter means, from the parameter class's own docstring.

Every node's parameters are the fields of a frozen dataclass whose docstring lists them in a
Google-style ``Attributes:`` section, units in brackets (``idle_timeout_s: flush the buffer
after this long without input [s]``). :func:`field_docs` reads that section, so the text a
reader finds in the code is the text ``ros2 param describe`` shows (``ros_io`` puts it in each
parameter's ``ParameterDescriptor``): one place for it, not a second copy that drifts.
"""

from __future__ import annotations

import inspect
import re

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

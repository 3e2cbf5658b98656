"""Mutations of real text motion files for fuzz tests (shared by the reader tests)."""

from __future__ import annotations

from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

#: Hypothesis settings of the readers' fuzz tests: reproducible, no deadline.
FUZZ_SETTINGS = settings(
    max_examples=150,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

MUTATION = st.tuples(
    st.sampled_from(['replace', 'insert', 'delete', 'drop_line', 'dup_line', 'swap_lines']),
    st.floats(0.0, 1.0, exclude_max=True),
    st.floats(0.0, 1.0, exclude_max=True),
    st.binary(min_size=1, max_size=4),
)


def mutate_bytes(data: bytes, mutations: list[tuple[str, float, float, bytes]]) -> bytes:
    """Apply byte- and line-level mutations at relative positions."""
    for op, where, other, payload in mutations:
        if op in ('replace', 'insert', 'delete'):
            i = int(where * len(data)) if data else 0
            if op == 'replace':
                data = data[:i] + payload + data[i + len(payload) :]
            elif op == 'insert':
                data = data[:i] + payload + data[i:]
            else:
                data = data[:i] + data[i + 1 + int(other * 40) :]
        else:
            lines = data.split(b'\n')
            i, k = int(where * len(lines)), int(other * len(lines))
            if op == 'drop_line':
                del lines[i]
            elif op == 'dup_line':
                lines.insert(i, lines[i])
            else:
                lines[i], lines[k] = lines[k], lines[i]
            data = b'\n'.join(lines)
    return data

"""The fuzz suite of issue 20: damaged bags, broken parameter files and bad arguments.

Every case makes its damaged input in a temporary folder (seeded, from copies of the
reference bags and the shipped parameter files; the originals are never touched), runs the
real entry point as a subprocess (``scripts/run PKG EXE ...``) and sorts what happened into
an outcome class (:mod:`fuzz.outcome`). ``tests/test_fuzz.py`` runs the cases under pytest;
``python tests/fuzz/table.py`` runs them all and prints the outcome classes per case group.
See ``docs/fuzz.md``.
"""

"""puppet_bringup: the whole graph brought up and assessed (SPEC §2.5, §3).

The graph as data (:mod:`.graph_spec`), its launch files' logic (``ros_launch``, ``launch/``),
``run_trials`` (``ros_orchestrator``), the offline chain (:mod:`.trial_pipeline`, :mod:`.offline`,
``learn``) and the report of a recorded run (:mod:`.report`, ``report``).
"""

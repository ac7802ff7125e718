"""Evaluation as in the paper's section 4: the goal-switching navigation protocol and coverage episodes
(`episodes`), SPL, success and the distance breakdown (`metrics`), the agents under test (`agents`: ours and
Random), the SPTM baseline (`sptm`), `run_eval` (`selfnav eval`), the memory graph's fidelity (`graph_fidelity`),
time per part (`timing`) and the report with its plots (`report`)."""

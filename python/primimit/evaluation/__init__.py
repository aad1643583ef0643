"""Evaluation: the paper's metrics, events a recording carries, and the paper's experiment.

``metrics`` (`primimit.evaluate`: Sec. 6's measures, DESIGN.md section 7), ``events``
(`primimit.event_evaluation`: scores against action points such as MSRC-12's) and
``experiment`` (`primimit.experiment`: Sec. 6 as functions). The experiment's parts are
private here: its per-stream evaluation (``_experiment_streams``), the reconstructor and robot
it plugs in (``_plugins``), and its result types with their JSON form (``_results``,
``_motion_results``, ``_sweep_results``, ``_results_json``).
"""

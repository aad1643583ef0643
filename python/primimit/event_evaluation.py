"""Evaluation against the events a recording carries, such as MSRC-12 action points.

The public path of these names; the code is in ``primimit/evaluation/events.py``.
"""

from .evaluation.events import (
    EventEvaluation,
    InstanceResult,
    evaluate_events,
)

__all__ = [
    "EventEvaluation",
    "InstanceResult",
    "evaluate_events",
]

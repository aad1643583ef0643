"""Reports: the paper's experiment as a self-contained HTML page, and a batch's corpus.

``_html`` writes the experiment's report (`write_report`), from its figures (``_figures``,
``_paths``, drawn on ``_canvas``) and tables (``_tables``); ``_corpus`` writes the corpus
report of `primimit.batch`'s results (`write_corpus_report`, ``primimit report RESULTS``).
"""

from ._corpus import write_corpus_report
from ._html import (
    Check,
    expectations,
    summary_markdown,
    write_report,
)

__all__ = [
    "Check",
    "expectations",
    "summary_markdown",
    "write_corpus_report",
    "write_report",
]

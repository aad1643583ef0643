"""A self-contained HTML report of the paper's experiment (figures, tables, numbers).

TODO folder contents.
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

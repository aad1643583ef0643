"""The ``primimit`` command line.

``_main`` builds the parser and runs ``demo``, ``classify``, ``match`` and ``experiment``;
each other command has its module (``_imitate``, ``_evaluate``, ``_learn``, ``_live``,
``_batch``). ``_input`` reads a command's input, ``_output`` writes and prints its results,
``_progress`` draws progress bars on a terminal.
"""

from ._main import (
    main,
)

__all__ = [
    "main",
]

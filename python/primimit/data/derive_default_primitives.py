"""Write ``default_primitives.json`` beside this file: the shipped default primitive set.

Run ``python -m primimit.data.derive_default_primitives`` after changing the synthetic
performer; ``tests/test_synth_default_set.py`` checks that the file is byte-identical to a
fresh derivation, so a stale file fails the tests. See ``primimit.synth._derive`` for what
the set is derived from.
"""

from __future__ import annotations

import sys
from pathlib import Path

DEFAULT_PATH = Path(__file__).with_name("default_primitives.json")


def main(argv: list[str] | None = None) -> int:
    """Derive the set and save it (to the path given as the only argument, if any)."""
    from primimit.synth import derive_default_primitives

    args = sys.argv[1:] if argv is None else argv
    target = Path(args[0]) if args else DEFAULT_PATH
    derive_default_primitives().save(target)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

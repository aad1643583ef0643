"""``python -m primimit.synth``: write the performer's hand-path plots or a motion file.

Usage::

    python -m primimit.synth plots DIR [--seed N]     # training + six test motions as PNG
    python -m primimit.synth save NAME PATH [--seed N] [--speed X] [--clean]

``NAME`` is ``training`` or one of the test motions; ``PATH`` ends in ``.json`` or ``.npz``.
"""

from __future__ import annotations

import argparse
import sys

from ..errors import PrimimitError


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    from . import TEST_MOTIONS, save_hand_path_plots, test_motion, training_motion

    parser = argparse.ArgumentParser(prog="python -m primimit.synth")
    sub = parser.add_subparsers(dest="command", required=True)
    plots = sub.add_parser("plots", help="write hand-path PNGs of the built-in motions")
    plots.add_argument("out_dir")
    plots.add_argument("--seed", type=int, default=0)
    save = sub.add_parser("save", help="write a built-in motion to .json or .npz")
    save.add_argument("name", choices=("training", *TEST_MOTIONS))
    save.add_argument("path")
    save.add_argument("--seed", type=int, default=0)
    save.add_argument("--speed", type=float, default=1.0)
    save.add_argument("--clean", action="store_true", help="no variability or tracker noise")
    args = parser.parse_args(argv)
    try:
        if args.command == "plots":
            for path in save_hand_path_plots(args.out_dir, seed=args.seed):
                sys.stdout.write(f"{path}\n")
            return 0
        options = {"seed": args.seed, "speed": args.speed, "clean": args.clean}
        if args.name == "training":
            motion = training_motion(**options)
        else:
            motion = test_motion(args.name, **options)
        sys.stdout.write(f"{motion.save(args.path)}\n")
    except PrimimitError as exc:
        sys.stderr.write(f"error: {exc}\n")
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

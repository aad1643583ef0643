"""Progress on the command line's long steps, drawn by tqdm on a terminal and nowhere else.

The library reports progress as ``progress(message, done, total)`` callbacks between its
native calls (never from inside a kernel); `Progress.update` is such a callback. A step
that is one long native call (the torso's rollout) runs through `Progress.wait`, which
keeps the bar's clock moving while the call runs in a worker thread. The bar is drawn only
when stderr is a terminal and ``--quiet`` was not given: a log, a pipe or CI gets nothing.
"""

from __future__ import annotations

import sys
import threading
import weakref
from collections.abc import Callable
from typing import Any, ClassVar, TextIO, TypeVar

from tqdm import tqdm

__all__ = ["Progress"]

T = TypeVar("T")


class _CurrentStderr:
    """Writes to whatever ``sys.stderr`` is at the time of the write.

    Video reading points ``sys.stderr`` at a copy of the terminal while MediaPipe's own
    log lines (written to file descriptor 2) go to the null device; a bar that held the
    old object would vanish with them.
    """

    def write(self, text: str) -> int:
        return sys.stderr.write(text)

    def flush(self) -> None:
        sys.stderr.flush()

    def isatty(self) -> bool:
        isatty = getattr(sys.stderr, "isatty", None)
        return bool(isatty()) if callable(isatty) else False


class Progress:
    """A progress bar on stderr for long steps, silenced by ``--quiet`` and off a terminal.

    Parameters
    ----------
    quiet : bool
        Draw nothing.
    stream : text stream, optional
        Where to draw (default: the current ``sys.stderr``); drawn only if it is a terminal.
    """

    _drawing: ClassVar[weakref.WeakSet[Progress]] = weakref.WeakSet()

    def __init__(self, *, quiet: bool, stream: TextIO | None = None) -> None:
        self.stream: Any = stream if stream is not None else _CurrentStderr()
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = not quiet and callable(isatty) and bool(isatty())
        self._bar: Any = None  # a tqdm bar while one is drawn

    def update(self, message: str, done: int, total: int) -> None:
        """Show that ``done`` of ``total`` steps are done, the last being ``message``."""
        if not self.enabled:
            return
        if self._bar is None or self._bar.total != total:
            self.finish()
            self._bar = tqdm(
                desc=message[:40],
                total=total,
                file=self.stream,
                dynamic_ncols=True,
                mininterval=0,  # a few steps, or one frame of pose estimation: draw each
                leave=False,
                bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} [{elapsed}]",
            )
            Progress._drawing.add(self)
        self._bar.set_description_str(message[:40], refresh=False)
        if done != self._bar.n:
            self._bar.update(done - self._bar.n)
        else:
            self._bar.refresh()

    def wait(self, message: str, done: int, total: int, work: Callable[[], T]) -> T:
        """Run ``work()`` as step ``done`` of ``total``, the bar's clock moving meanwhile.

        The work runs in a worker thread only when a bar is drawn; its exception, if any,
        is raised here.
        """
        if not self.enabled:
            return work()
        self.update(message, done - 1, total)
        result: list[T] = []
        failure: list[BaseException] = []

        def run() -> None:
            try:
                result.append(work())
            except BaseException as exc:  # handed to the caller's thread
                failure.append(exc)

        worker = threading.Thread(target=run, daemon=True)
        worker.start()
        while worker.is_alive():
            worker.join(0.5)
            if self._bar is not None:
                self._bar.refresh()
        if failure:
            raise failure[0]
        self.update(message, done, total)
        return result[0]

    def finish(self) -> None:
        """Remove the bar (the command's own output follows)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    @classmethod
    def finish_all(cls) -> None:
        """Remove every bar still drawn: before an error line, which must start a line."""
        for progress in list(cls._drawing):
            progress.finish()

    @classmethod
    def print_line(cls, text: str, file: TextIO | None = None) -> None:
        """Print one line to ``file`` (default stderr) without breaking a drawn bar."""
        bars = [progress._bar for progress in cls._drawing if progress._bar is not None]
        for bar in bars:
            bar.clear()
        print(text, file=file if file is not None else sys.stderr, flush=True)
        for bar in bars:
            bar.refresh()

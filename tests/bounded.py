"""Run a snippet of Python in a child process under a memory and a time limit.

The hostile-input tests (issue 22) must hold a call to "a typed primimit error, or the
documented result, in under a second and under 200 MB": a call that hangs, allocates
without bound or dies must fail the test, not take the test run with it. Each call runs in
its own process, forked from a server that has already imported primimit (so a call costs
a fork, not an interpreter start), with ``RLIMIT_AS`` set to the child's address space at
the start plus ``memory_mb`` and ``RLIMIT_CPU`` as a backstop; the parent kills a child
that outlives ``timeout_s``.

The snippet is source text executed with ``names`` as its globals; it may set ``result``
to a picklable value to hand back.
"""

from __future__ import annotations

import multiprocessing
import resource
import threading
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from multiprocessing.connection import Connection
from typing import Any

_CONTEXT: Any = None


@dataclass(frozen=True)
class Outcome:
    """What a bounded call did.

    ``kind`` is ``"ok"``, ``"raised"``, ``"died"`` (killed by a signal or exited without a
    report) or ``"timeout"``. For ``"raised"``, ``error`` is the class name
    (``primimit.errors.ParameterError``), ``primimit`` says whether it is a
    ``PrimimitError`` and ``message`` is its text (or the traceback of anything else).
    """

    kind: str
    error: str = ""
    message: str = ""
    primimit: bool = False
    result: Any = None
    elapsed_s: float = 0.0

    def describe(self) -> str:
        """One line for an assertion message."""
        return f"{self.kind} {self.error} after {self.elapsed_s:.2f} s: {self.message[:2000]}"


def _context() -> Any:
    global _CONTEXT
    if _CONTEXT is None:
        _CONTEXT = multiprocessing.get_context("forkserver")
        _CONTEXT.set_forkserver_preload(["numpy", "primimit", "primimit.io", "primimit.synth"])
    return _CONTEXT


def _address_space_bytes() -> int:
    with open("/proc/self/status") as status:  # noqa: PTH123 (a /proc file, read once)
        for line in status:
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
    return 0


def _child(code: str, names: dict[str, Any], memory_mb: int, cpu_s: int, pipe: Connection) -> None:
    resource.setrlimit(
        resource.RLIMIT_AS, (_address_space_bytes() + memory_mb * 2**20, resource.RLIM_INFINITY)
    )
    resource.setrlimit(resource.RLIMIT_CPU, (cpu_s, cpu_s + 1))
    import warnings

    from primimit.errors import PrimimitError, PrimimitWarning

    # As the test suite does (filterwarnings = error), a warning is a failure; primimit's
    # own warnings are documented results.
    warnings.simplefilter("error")
    warnings.simplefilter("ignore", PrimimitWarning)
    scope = dict(names)
    start = time.perf_counter()
    try:
        exec(code, scope)
        report = ("ok", "", "", False, scope.get("result"))
    except BaseException as exc:  # anything at all is reported, and judged by the test
        error = f"{type(exc).__module__}.{type(exc).__qualname__}"
        mine = isinstance(exc, PrimimitError)
        text = str(exc) if mine else "".join(traceback.format_exception(exc))
        report = ("raised", error, text, mine, None)
    pipe.send((*report, time.perf_counter() - start))


def run_bounded(
    code: str, *, memory_mb: int = 200, timeout_s: float = 5.0, **names: Any
) -> Outcome:
    """Run ``code`` in a child process under the limits; return what it did."""
    context = _context()
    receive, send = context.Pipe(duplex=False)
    child = context.Process(
        target=_child, args=(code, names, memory_mb, max(1, int(timeout_s) + 1), send)
    )
    start = time.perf_counter()
    child.start()
    send.close()
    try:
        report = receive.recv() if receive.poll(timeout_s) else None
    except EOFError:  # the child died before reporting
        report = None
    elapsed = time.perf_counter() - start
    child.join(1.0)
    if child.is_alive():
        child.kill()
        child.join()
    receive.close()
    if report is None:
        if child.exitcode is None or child.exitcode == -9:
            return Outcome("timeout", elapsed_s=elapsed)
        return Outcome("died", message=f"exit code {child.exitcode}", elapsed_s=elapsed)
    kind, error, message, mine, result, call_s = report
    return Outcome(kind, error, message, mine, result, call_s)


def assert_refused(
    code: str, match: str = "", *, memory_mb: int = 200, timeout_s: float = 1.0, **names: Any
) -> Outcome:
    """Assert that ``code`` raises a primimit error containing ``match`` within the limits.

    The time limit is checked on the call's own wall time, measured in the child; the
    child is killed at ``timeout_s`` + 4 s (a margin for a loaded machine).
    """
    outcome = run_bounded(code, memory_mb=memory_mb, timeout_s=timeout_s + 4.0, **names)
    assert outcome.kind == "raised" and outcome.primimit, outcome.describe()
    assert match in outcome.message, outcome.describe()
    assert outcome.elapsed_s < timeout_s, outcome.describe()
    return outcome


def in_threads(call: Callable[[], object], count: int) -> list[object]:
    """Run ``call`` in ``count`` threads released together; return each result or exception."""
    outcomes: list[object] = []
    start = threading.Barrier(count)

    def run() -> None:
        start.wait()
        try:
            outcomes.append(call())
        except BaseException as exc:  # every outcome is kept, for the test to judge
            outcomes.append(exc)

    threads = [threading.Thread(target=run) for _ in range(count)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    return outcomes

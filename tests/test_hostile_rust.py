"""Issue 22, items 5 and 8: the Rust core neither aborts Python nor ignores Ctrl-C.

Item 5: calibrated ``classify`` with 20,000 descriptions on 3,000 frames under a 1.2 GiB
address-space limit died by SIGABRT (``memory allocation of 1319493632 bytes failed`` in
``decode_with_boundaries``, since removed with the calibrated mode; the decoder that
replaced it is held to the same case). Every buffer whose size follows from the input is now
allocated fallibly (``rust/memory.rs``) and a refusal is a ``MemoryError`` naming the
buffer and its size. Each case runs in a child process under ``RLIMIT_AS``
(tests/bounded.py); before the fix each one died.

Item 8: SIGINT 6 s into a 17 s paper-mode kernel was honoured 14.9 s later. The response
now runs in parts with a signal check between them, and the decoder's dynamic programme
checks for a stop while the caller's thread
watches for signals. Each case sends SIGINT about a second into a call that takes about
10 s and must end with ``KeyboardInterrupt`` within a few seconds (a generous bound: this
is not a timing benchmark).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from bounded import run_bounded
from command import interruptible

_LINES = """
import numpy as np
rng = np.random.default_rng(0)
X = np.cumsum(rng.normal(size=(N, 2)), axis=0)
"""


def _out_of_memory(code: str, memory_mb: int, **names: object) -> str:
    outcome = run_bounded(_LINES + code, memory_mb=memory_mb, timeout_s=60.0, **names)
    assert outcome.kind == "raised", outcome.describe()
    assert outcome.error == "builtins.MemoryError", outcome.describe()
    # (bounded.py reports a non-primimit error as its traceback: the message ends it)
    return outcome.message.rstrip().rsplit("\n", 1)[-1]


_MODEL = """
from primimit import _core
from primimit.decoder import DecoderConfig
c = DecoderConfig()
one = np.tile([1.0, 0.0], (20, 1))
fields = (c.kappa, c.segment_cost, c.warp_cost, c.max_stays, c.max_skip, c.sample_step,
          c.tempo_range, c.lap, c.smoothing_frames, c.floor_sigmas, c.rest_radius)
"""


def test_the_decoder_refuses_a_model_past_its_state_limit_before_building_it() -> None:
    # the case (20,000 descriptions on 3,000 frames) through the binding of the
    # decoder that replaced the calibrated mode (a PrimitiveSet of 20,000 takes a minute
    # of Python to build): about 2.6 million states, counted and refused before any is built
    outcome = run_bounded(
        _LINES
        + _MODEL
        + "_core.DecoderModel(_core.PrimitiveBank([one] * 20000), list(range(20000)), *fields)",
        memory_mb=100,
        timeout_s=20.0,
        N=3000,
    )
    assert outcome.kind == "raised" and outcome.primimit, outcome.describe()
    assert outcome.message.startswith(
        "primitives: expected descriptions that make at most 1000000 decoder states"
    ), outcome.message


def test_the_decoder_model_is_a_memory_error_when_its_tables_do_not_fit() -> None:
    # 1,000 descriptions, under the state limit, but their tables are past 20 MB
    message = _out_of_memory(
        _MODEL
        + "_core.DecoderModel(_core.PrimitiveBank([one] * 1000), list(range(1000)), *fields)",
        memory_mb=20,
        N=3,
    )
    assert message.startswith("MemoryError: decoder model states: could not allocate"), message


def test_a_response_matrix_past_memory_is_a_memory_error() -> None:
    message = _out_of_memory(
        """
import primimit as pm
one = np.tile([1.0, 0.0], (20, 1))
pm.respond(X, pm.PrimitiveSet.from_arrays([one] * 2000), keep_responses=True)
""",
        memory_mb=150,
        N=20_000,
    )
    # 2000 descriptions x 19,999 gradients x 8 bytes
    assert message == (
        "MemoryError: responses (descriptions x frames): could not allocate 319984000 bytes"
    )


def test_match_many_refuses_its_table_before_matching() -> None:
    # 6000 x 6000 distances (288 MB), refused before any of the 36 million alignments
    # (``match_many`` allocates its own table first; the binding is checked on its own)
    message = _out_of_memory(
        """
from primimit import _core
one = np.tile([1.0, 0.0], (2, 1))
_core.match_distances([X] * 6000, [one] * 6000, 2, None, 1)
""",
        memory_mb=200,
        N=3,
    )
    assert message == (
        "MemoryError: match distances (segments x descriptions): could not allocate "
        "288000000 bytes"
    )


def _interrupted(code: str, delay_s: float = 1.0) -> tuple[int, str, float]:
    """Run ``code`` in a fresh interpreter, SIGINT it ``delay_s`` after it prints "ready"."""
    child = subprocess.Popen(
        [sys.executable, "-c", code],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=dict(os.environ),
        preexec_fn=interruptible,
    )
    assert child.stdout is not None
    ready = child.stdout.readline()
    assert ready.strip() == "ready", child.communicate(timeout=60)
    time.sleep(delay_s)
    child.send_signal(signal.SIGINT)
    sent = time.perf_counter()
    _, err = child.communicate(timeout=120)
    return child.returncode, err, time.perf_counter() - sent


_SET = """
import numpy as np, primimit as pm
rng = np.random.default_rng(0)
X = np.cumsum(rng.normal(size=({n}, 2)), axis=0)
base = pm.PrimitiveSet.default()
SET = pm.PrimitiveSet.from_arrays([g for g in base.gradients for _ in range({copies})])
print("ready", flush=True)
"""

# Each call takes several seconds on the development machine (2 cores), longer than the
# second before SIGINT; the call repeats so that a faster kernel (issue 26 made the paper
# mode's about 3x faster, and its calls then ended before the signal) still gets it mid-call.
CALLS = {
    "respond": ("pm.respond(X, SET)", 10**6, 60),
    "classify paper": ("pm.classify(X, SET, mode='paper')", 10**6, 60),
    "classify decoder": ("pm.classify(X, SET, mode='decoder')", 300_000, 1),
}


@pytest.mark.parametrize("case", sorted(CALLS))
def test_ctrl_c_ends_a_long_call(case: str) -> None:
    call, n, copies = CALLS[case]
    code = _SET.format(n=n, copies=copies) + f"while True:\n    {call}\n"
    returncode, err, after_s = _interrupted(code)
    assert "KeyboardInterrupt" in err, err[-2000:]
    assert returncode != 0
    assert after_s < 4.0, f"{case}: ended {after_s:.1f} s after SIGINT"


def test_classify_refuses_a_set_past_the_decoder_s_state_limit_before_any_work() -> None:
    # through the public API (it took 32 s to refuse: the model's groups read the set's
    # kinds once per description, a tuple of all 20,000 each time; now 0.02 s)
    import numpy as np

    import primimit as pm

    one = np.tile([1.0, 0.0], (20, 1))
    many = pm.PrimitiveSet.from_arrays([one] * 20000)
    x = np.cumsum(np.random.default_rng(0).normal(size=(3000, 2)), axis=0)
    with pytest.raises(pm.ParameterError, match=r"^primitives: expected descriptions that"):
        pm.classify(x, many, mode="decoder")

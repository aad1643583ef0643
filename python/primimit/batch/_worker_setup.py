"""Imported by each local worker process as it starts (Dask's ``preload``).

A terminal's Ctrl-C sends SIGINT to the whole process group, the workers too; the driver
stops the cluster itself (`primimit.batch.run`), so a worker ignores it rather than die
in the middle of a task with a traceback on the user's terminal.
"""

from __future__ import annotations

import signal
import threading

if threading.current_thread() is threading.main_thread():
    signal.signal(signal.SIGINT, signal.SIG_IGN)

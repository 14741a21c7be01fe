"""Children that die with the process that started them, however it ends (SIGKILL included).

`muzero up` starts every service and its redis-server in a session of its own (so that Ctrl-C
reaches `up` alone, which then stops them in order). A session of its own also means nothing
ends them when `up` is SIGKILLed or its terminal hangs up: they would train and write on,
orphaned. Linux's parent-death signal (prctl PR_SET_PDEATHSIG, set in the child between fork
and exec) has the kernel send a signal to the child when its parent goes.

The signal follows the *thread* that forked the child: start children from a thread that lives
as long as they should (`muzero up`, the chaos harness and the tests start them from the main
thread). Elsewhere than Linux there is no such signal and this does nothing."""

from __future__ import annotations

import ctypes
import os
import signal
import sys
from collections.abc import Callable

PR_SET_PDEATHSIG = 1
# set in a service's environment: it exits once its starter is gone (services/serve.py)
EXIT_WITH_PARENT_ENV = "MUZERO_EXIT_WITH_PARENT"

# resolved once, here: a preexec function should do as little as it can between fork and exec
_prctl = ctypes.CDLL(None, use_errno=True).prctl if sys.platform.startswith("linux") else None


def die_with_parent(sig: signal.Signals = signal.SIGTERM) -> Callable[[], None] | None:
    """A `preexec_fn` for subprocess.Popen: the child gets `sig` when this process (its forking
    thread) dies; None where the platform has no parent-death signal."""
    if _prctl is None:
        return None
    parent = os.getpid()
    number = int(sig)

    def preexec() -> None:
        _prctl(PR_SET_PDEATHSIG, number, 0, 0, 0)
        if os.getppid() != parent:  # the parent died before the signal was armed: it never comes
            os.kill(os.getpid(), number)
    return preexec

"""Whether this process may fork a worker (figures rendered beside a run, shooting segments)."""
from __future__ import annotations

import sys


def fork_is_safe() -> bool:
    """Whether this process can fork a child: a POSIX fork start method, not
    macOS (its frameworks are not fork-safe), and no other thread (a thread
    holding a lock at the fork would leave it held in the child; IPython kernels
    always run threads)."""
    import multiprocessing
    import threading
    return ("fork" in multiprocessing.get_all_start_methods() and sys.platform != "darwin"
            and threading.active_count() == 1)

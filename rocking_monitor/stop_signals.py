"""SIGINT and SIGTERM as a request to stop, installed as early as a process can (stdlib only,
so the ``rocking-monitor node`` command installs it before its heavy imports): a signal
during start-up is then seen by the node's loop instead of killing the process mid-import."""

import signal

REQUESTED: list[int] = []  #: the signals received so far


def _on_signal(signum, _frame) -> None:
    REQUESTED.append(signum)


def install() -> dict:
    """Route SIGINT and SIGTERM to :data:`REQUESTED`; returns the previous handlers."""
    previous = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        current = signal.getsignal(sig)
        if current is not _on_signal:
            previous[sig] = signal.signal(sig, _on_signal)
    return previous

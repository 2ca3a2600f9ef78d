"""SIGINT and SIGTERM as a request to stop, installed as early as a process can (stdlib only,
so the ``rocking-monitor node`` command installs it before its heavy imports): a signal
during start-up is then seen by the node's loop instead of killing the process mid-import."""

import contextlib
import signal
import sys
import threading

REQUESTED: list[int] = []  #: the signals received so far
_INTERRUPTIBLE: list[bool] = []


def _on_signal(signum, _frame) -> None:
    REQUESTED.append(signum)
    if _INTERRUPTIBLE:
        raise KeyboardInterrupt


@contextlib.contextmanager
def interruptible():
    """Within it a stop request interrupts at once (KeyboardInterrupt), for long work that
    holds no resource, such as compiling the kernels at start-up: a signal that came before
    it interrupts on entry."""
    if REQUESTED:
        raise KeyboardInterrupt
    previous_hook = sys.unraisablehook

    def ask_again(unraisable) -> None:
        # the interrupt landed inside a C callback (llvmlite's object cache, while numba
        # compiles), which swallows it: deliver the signal again, to land in Python code.
        # Not from here: raised inside this hook, the interrupt is itself unraisable
        # ("Exception ignored in sys.unraisablehook", and the compile went on); a moment
        # later from another thread, it reaches the main thread's next Python line
        if unraisable.exc_type is not None and issubclass(unraisable.exc_type,
                                                          KeyboardInterrupt):
            if _INTERRUPTIBLE:
                again = threading.Timer(0.005, signal.raise_signal, (signal.SIGINT,))
                again.daemon = True
                again.start()
            return
        previous_hook(unraisable)

    _INTERRUPTIBLE.append(True)
    sys.unraisablehook = ask_again
    try:
        yield
    finally:
        _INTERRUPTIBLE.pop()
        sys.unraisablehook = previous_hook
    if REQUESTED:  # asked for while it ran, and the interrupt was lost anyway
        raise KeyboardInterrupt


def install() -> dict:
    """Route SIGINT and SIGTERM to :data:`REQUESTED`; returns the previous handlers."""
    previous = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        current = signal.getsignal(sig)
        if current is not _on_signal:
            previous[sig] = signal.signal(sig, _on_signal)
    return previous

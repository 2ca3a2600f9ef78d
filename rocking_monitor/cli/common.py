"""What the subcommands share: the one way a user error ends a command, and the one way a
range of values is written on the command line."""

from __future__ import annotations

import sys

import numpy as np


def fail(command: str, message: str) -> int:
    """Say what is wrong on stderr (``rocking-monitor COMMAND: MESSAGE``); the exit code 2."""
    print(f'rocking-monitor {command}: {message}', file=sys.stderr)
    return 2


def value_range(text: str) -> np.ndarray:
    """``start:stop:step``, stop included (as the sweeps read it); ValueError naming the
    form when it is not one."""
    try:
        start, stop, step = (float(x) for x in text.split(':'))
    except ValueError:
        raise ValueError(f'a range is start:stop:step (got {text!r})') from None
    if not step > 0 or stop < start:
        raise ValueError(f'range {text!r}: need step > 0 and stop >= start')
    return np.round(np.arange(start, stop + 1e-9, step), 10)

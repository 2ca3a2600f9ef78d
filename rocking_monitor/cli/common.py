"""What the subcommands share: the one way a user error ends a command, the check that no
output overwrites an input, and the one way a range of values is written on the command
line."""

from __future__ import annotations

import os
import pathlib
import sys

import numpy as np


def fail(command: str, message: str) -> int:
    """Say what is wrong on stderr (``rocking-monitor COMMAND: MESSAGE``); the exit code 2."""
    print(f'rocking-monitor {command}: {message}', file=sys.stderr)
    return 2


def _same_or_inside(out: pathlib.Path, source: pathlib.Path) -> bool:
    """``out`` is ``source`` (by its resolved path, or the same file under another name: a
    hard link), or lies inside it where ``source`` is a folder (a rosbag2 bag)."""
    out_real, source_real = pathlib.Path(os.path.realpath(out)), pathlib.Path(
        os.path.realpath(source))
    if out_real == source_real or (source_real.is_dir() and source_real in out_real.parents):
        return True
    try:
        return out.exists() and source.exists() and os.path.samefile(out, source)
    except OSError:
        return False


def overwrite_problem(inputs: dict[str, object], outputs: list[tuple[str, object]]
                      ) -> str | None:
    """What is wrong when an output path (``(option name, path)``; path ``None`` for an
    option not given) would write over an input (``{option name: path}``) or another
    output, else None. Why: ``replay bag.mcap --out bag.mcap`` wrote its states over the
    recorded deck and lost it."""
    given = [(name, pathlib.Path(path)) for name, path in outputs if path is not None]
    for name, out in given:
        for source_name, source in inputs.items():
            if source is not None and _same_or_inside(out, pathlib.Path(source)):
                return (f'{name} {out} would write over the input {source_name} {source}; '
                        f'choose another {name} (nothing was written)')
    for i, (name, out) in enumerate(given):
        for other, path in given[i + 1:]:
            if _same_or_inside(out, path):
                return f'{name} and {other} both name {out}; give each its own file'
    return None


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

"""A one-line progress bar on stderr (only when stderr is a terminal, or when forced)."""

from __future__ import annotations

import sys
import time


class Progress:
    """``Progress('replay')(stage, fraction)`` redraws ``replay: stage [####....] 42%``."""

    def __init__(self, label: str, enabled: bool | None = None, stream=None) -> None:
        self.label = label
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self._last = 0.0
        self._stage = ''

    def __call__(self, stage: str, fraction: float) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if stage == self._stage and fraction < 1.0 and now - self._last < 0.1:
            return
        if stage != self._stage and self._stage:
            self.stream.write('\n')
        self._stage, self._last = stage, now
        filled = int(30 * min(max(fraction, 0.0), 1.0))
        self.stream.write(f'\r{self.label}: {stage:<10} [{"#" * filled}{"." * (30 - filled)}] '
                          f'{100 * fraction:5.1f}%')
        self.stream.flush()

    def done(self) -> None:
        if self.enabled and self._stage:
            self.stream.write('\n')
            self.stream.flush()

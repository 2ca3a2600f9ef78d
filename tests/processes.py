"""Running a long-lived command as a user would: start it, wait for a line, stop it."""

import signal
import subprocess
import time


def run_until_line(cmd, text, timeout=120.0, **popen):
    """Start ``cmd``, read its output until a line holds ``text`` (or it ends, or
    ``timeout`` [s]), then SIGINT it. Returns ``(lines before, rest of output, returncode)``."""
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            **popen)
    lines = []
    end = time.monotonic() + timeout
    try:
        while time.monotonic() < end:
            line = proc.stdout.readline()
            lines.append(line)
            if text in line or not line:
                break
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    return lines, out, proc.returncode

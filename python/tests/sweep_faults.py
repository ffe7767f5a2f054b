# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Runners with injected faults for test_sweep.py (imported by name in the sweep's worker
processes): they fail, or kill their worker, for chosen seeds before running the real run."""
import os
import pathlib
import signal

from lara import sweep


def _first_attempt(marker_dir: str, key: str) -> bool:
    marker = pathlib.Path(marker_dir) / key
    if marker.exists():
        return False
    marker.touch()
    return True


def faulty(task):
    """Seed 101: fails once. Seed 102: always fails. Seed 103: its worker dies on the first try."""
    key, text, seed = task
    markers = os.environ["LARA_TEST_MARKERS"]
    if seed == 101 and _first_attempt(markers, key):
        return {"key": key, "error": "RuntimeError: injected failure (first attempt)", "elapsed": 0.0}
    if seed == 102:
        return {"key": key, "error": "RuntimeError: injected failure (every attempt)", "elapsed": 0.0}
    if seed == 103 and _first_attempt(markers, key):
        os.kill(os.getpid(), signal.SIGKILL)
    return sweep.execute(task)


def crasher(task):
    """Seed 100 kills its worker every time; the other seeds run."""
    key, text, seed = task
    if seed == 100:
        os.kill(os.getpid(), signal.SIGKILL)
    return sweep.execute(task)

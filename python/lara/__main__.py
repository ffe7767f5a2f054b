# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""The `lara` command line from the Python package: ``lara ...`` (the console entry point) and
``python -m lara ...`` run the compiled runner installed with the package (``lara/bin/lara``),
the same program the CMake build makes (apps/); ``lara sweep ...`` is lara.sweep's command
line."""

from __future__ import annotations

import os
import pathlib
import re
import subprocess
import sys
from typing import List, Optional

__all__ = ["cli_path", "main"]


def cli_path() -> pathlib.Path:
    """Where the package keeps the compiled command line."""
    return pathlib.Path(__file__).resolve().parent / "bin" / ("lara.exe" if os.name == "nt" else "lara")


def _names_gymnasium_problem(args: List[str]) -> bool:
    """True for ``run`` of a gymnasium:<id> problem or of a file whose [problem] name is one."""
    if args[:1] != ["run"]:
        return False
    for a in args[1:]:
        if a.startswith("gymnasium:"):
            return True
        if a.endswith(".toml") and os.path.isfile(a):
            try:
                text = pathlib.Path(a).read_text()
            except (OSError, UnicodeDecodeError):
                return False
            return re.search(r'^\s*name\s*=\s*["\']gymnasium:', text, re.MULTILINE) is not None
    return False


def main(argv: Optional[List[str]] = None, in_process: bool = False) -> int:
    """Runs the compiled command line with `argv` (default: this process's arguments). Runs of
    Gymnasium environments (gymnasium:<id> problems) run in this interpreter, where they are
    registered; so does everything when `in_process` (the compiled runner's hand-over)."""
    args = sys.argv[1:] if argv is None else list(argv)
    if args[:1] == ["sweep"]:  # sweeps run in Python (lara.sweep); the rest is the compiled runner
        from lara.sweep import main as sweep_main

        return sweep_main(args[1:])
    if in_process or _names_gymnasium_problem(args):
        from lara import _core

        if not hasattr(_core, "_cli"):
            print("lara: this package was built without its command line (LARA_BUILD_APPS=ON)", file=sys.stderr)
            return 2
        sys.stdout.flush()
        return _core._cli(["lara", *args])
    exe = cli_path()
    if not exe.is_file():
        print(f"lara: the command-line runner is not installed with this package ({exe} is missing); "
              "reinstall lara with its apps (LARA_BUILD_APPS=ON)", file=sys.stderr)
        return 2
    if argv is None and os.name == "posix":
        os.execv(str(exe), [str(exe), *args])  # the runner becomes this process (signals, exit code)
    return subprocess.call([str(exe), *args])


if __name__ == "__main__":
    sys.exit(main())

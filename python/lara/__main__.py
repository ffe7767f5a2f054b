# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""The `lara` command line from the Python package: ``lara ...`` (the console entry point) and
``python -m lara ...`` run the compiled runner installed with the package (``lara/bin/lara``),
the same program the CMake build makes (apps/); ``lara sweep ...`` is lara.sweep's command
line."""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys
from typing import List, Optional

__all__ = ["cli_path", "main"]


def cli_path() -> pathlib.Path:
    """Where the package keeps the compiled command line."""
    return pathlib.Path(__file__).resolve().parent / "bin" / ("lara.exe" if os.name == "nt" else "lara")


def main(argv: Optional[List[str]] = None) -> int:
    """Runs the compiled command line with `argv` (default: this process's arguments)."""
    args = sys.argv[1:] if argv is None else list(argv)
    if args[:1] == ["sweep"]:  # sweeps run in Python (lara.sweep); the rest is the compiled runner
        from lara.sweep import main as sweep_main

        return sweep_main(args[1:])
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

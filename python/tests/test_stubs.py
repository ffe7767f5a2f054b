# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""The .pyi stubs of lara._core are installed, and they are what pybind11-stubgen makes of the
built module today: regenerated here and compared, so no signature can go stale."""

import pathlib
import subprocess
import sys

import pytest

import lara

ROOT = pathlib.Path(__file__).resolve().parents[2]
STUBS = ROOT / "python" / "lara" / "_core.pyi"


def committed_body():
    """The committed stubs without their hand-kept header (the leading comment lines)."""
    lines = STUBS.read_text().splitlines(keepends=True)
    start = next(i for i, line in enumerate(lines) if not line.startswith("#"))
    return "".join(lines[start:])


def test_stubs_are_installed_with_the_package():
    installed = pathlib.Path(lara.__file__).parent / "_core.pyi"
    assert installed.exists()
    assert installed.read_text() == STUBS.read_text()


def test_stubs_are_what_stubgen_makes_of_the_module(tmp_path):
    pytest.importorskip("pybind11_stubgen")  # setup.sh installs it (pinned), so CI always runs this
    subprocess.run([sys.executable, "-m", "pybind11_stubgen", "lara._core", "-o", str(tmp_path),
                    "--numpy-array-use-type-var", "--ignore-invalid-expressions", ".*"],
                   check=True, capture_output=True, text=True)
    generated = (tmp_path / "lara" / "_core.pyi").read_text()
    if generated != committed_body():
        (tmp_path / "regenerated.pyi").write_text(generated)
        pytest.fail("python/lara/_core.pyi is stale: regenerate it as its header says "
                    f"(the current stubs are in {tmp_path / 'lara' / '_core.pyi'})")

# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
import pathlib
import re

import lara

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_version_is_single_sourced_from_cmake():
    cmake = (ROOT / "CMakeLists.txt").read_text()
    declared = re.search(r"project\(lara VERSION ([0-9.]+)", cmake).group(1)
    assert lara.__version__ == declared


def test_public_names_are_exported():
    for name in lara.__all__:
        assert hasattr(lara, name), name


def test_package_is_typed():
    assert (pathlib.Path(lara.__file__).parent / "py.typed").exists()

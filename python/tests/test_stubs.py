# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""The .pyi stubs of lara._core are installed and name every public class, function and method."""

import ast
import inspect
import pathlib

import lara
from lara import _core

ROOT = pathlib.Path(__file__).resolve().parents[2]


def stub_names(path):
    tree = ast.parse(path.read_text())
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        if isinstance(node, ast.ClassDef):
            members[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)} | {
                t.id for n in node.body if isinstance(n, (ast.Assign, ast.AnnAssign))
                for t in (n.targets if isinstance(n, ast.Assign) else [n.target]) if isinstance(t, ast.Name)}
    return top, members


def test_stubs_are_installed_with_the_package():
    installed = pathlib.Path(lara.__file__).parent / "_core.pyi"
    assert installed.exists()
    assert installed.read_text() == (ROOT / "python" / "lara" / "_core.pyi").read_text()


def test_stubs_name_every_public_binding():
    top, members = stub_names(ROOT / "python" / "lara" / "_core.pyi")
    public = {n for n in dir(_core) if not n.startswith("_") and (inspect.isclass(getattr(_core, n)) or callable(getattr(_core, n)))}
    assert public - top == set(), "regenerate python/lara/_core.pyi (see its header)"
    for name in public:
        cls = getattr(_core, name)
        if inspect.isclass(cls):
            own = {m for m in vars(cls) if not m.startswith("_")}
            assert own - members.get(name, set()) == set(), f"{name}: regenerate python/lara/_core.pyi"

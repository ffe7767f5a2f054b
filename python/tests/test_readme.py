# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""The README's Python quick-start runs as written."""
import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_readme_python_blocks_run(capsys, tmp_path, monkeypatch):
    # in a scratch folder (the blocks write files), with the experiment files where they expect them
    (tmp_path / "experiments").symlink_to(ROOT / "experiments")
    monkeypatch.chdir(tmp_path)
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks, "the README has no Python quick-start"
    namespace = {}  # later blocks continue the earlier ones, as in one session
    for block in blocks:
        exec(compile(block, "README.md", "exec"), namespace)
    out = capsys.readouterr().out
    assert "1.4394" in out

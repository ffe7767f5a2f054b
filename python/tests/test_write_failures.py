# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""No data lost when a write fails: a file-size limit (RLIMIT_FSIZE, as `ulimit -f` sets) or a
read-only folder during a save, a world file, a trajectory or a whole run gives one clear error
naming the file and the reason, and leaves the earlier file of that name intact (byte for byte)
and no temporary file behind. Each case runs in its own process, so that the limit is its own."""
import json
import os
import pathlib
import resource
import shutil
import subprocess
import sys

import pytest

CLI = os.environ.get("LARA_CLI") or shutil.which("lara", path=str(pathlib.Path(sys.executable).parent))
LIMIT = 4096  # bytes: larger than the small files written first, smaller than what follows
running_as_root = hasattr(os, "geteuid") and os.geteuid() == 0


def _limited(limit):
    def apply():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return apply


def _python(code, cwd, limit=None):
    return subprocess.run([sys.executable, "-c", "import lara, numpy as np\n" + code], cwd=cwd, capture_output=True,
                          text=True, timeout=300, preexec_fn=_limited(limit) if limit else None)


def _leftovers(folder):
    return [p.name for p in pathlib.Path(folder).rglob("*") if ".tmp." in p.name]


SAVES = {
    "sarsa agent": ("a = lara.make_agent('sarsa', lara.make_problem('double-integrator'), "
                    "approximator={{'kind': 'cmac', 'tilings': 2, 'resolution': [{r}]}})\n"
                    "lara.run_episode(lara.make_problem('double-integrator').environment, "
                    "lara.make_problem('double-integrator').task, a, seed=1)\n", "a.save('{path}')"),
    "case memory": ("a = lara.CaseMemory(3); a.insert_many(np.arange({n}), np.random.default_rng(1).random(({n}, 3)))\n",
                    "a.save('{path}')"),
    "cmac": ("a = lara.Cmac(lara.BoxSpace([0.0] * 3, [1.0] * 3), lara.TileCoderParams(tilings=8, resolution=[{r}]))\n",
             "a.save('{path}')"),
}


@pytest.mark.parametrize("kind", sorted(SAVES))
def test_a_save_beyond_the_file_size_limit_fails_cleanly_and_keeps_the_old_file(tmp_path, kind):
    make, save = SAVES[kind]
    small = make.format(n=10, r=2)
    big = make.format(n=20000, r=30)
    target = tmp_path / "state.bin"
    # A first, small save fits under the limit ...
    first = _python(small + save.format(path=target), tmp_path, LIMIT)
    assert first.returncode == 0, first.stderr
    before = target.read_bytes()
    assert 0 < len(before) <= LIMIT
    # ... the second does not: one clear error, the first file unchanged, no temporary left.
    second = _python(big + "try:\n    " + save.format(path=target) + "\nexcept RuntimeError as e:\n    print(e)\n"
                     "else:\n    print('SAVED')", tmp_path, LIMIT)
    assert second.returncode == 0, second.stderr
    message = second.stdout.strip()
    assert message != "SAVED"
    assert "\n" not in message
    assert "state.bin" in message and "File too large" in message, message
    assert target.read_bytes() == before
    assert _leftovers(tmp_path) == []


@pytest.mark.skipif(running_as_root, reason="root writes into read-only folders")
def test_a_save_into_a_read_only_folder_fails_cleanly(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    (folder / "old.bin").write_bytes(b"old")
    folder.chmod(0o555)
    try:
        out = _python("m = lara.CaseMemory(2)\ntry:\n    m.save('ro/old.bin')\nexcept RuntimeError as e:\n"
                      "    print(e)", tmp_path)
    finally:
        folder.chmod(0o755)
    assert "old.bin" in out.stdout and "Permission denied" in out.stdout, out.stdout + out.stderr
    assert (folder / "old.bin").read_bytes() == b"old"
    assert _leftovers(folder) == []


def test_a_save_into_a_folder_that_cannot_hold_files_fails_cleanly(tmp_path):
    # What a read-only folder does for a non-root user, for root too: /proc/self holds no files.
    out = _python("m = lara.CaseMemory(2)\ntry:\n    m.save('/proc/self/state.bin')\nexcept RuntimeError as e:\n"
                  "    print(e)", tmp_path)
    assert "state.bin" in out.stdout and "cannot write" in out.stdout, out.stdout + out.stderr


def test_a_world_file_beyond_the_limit_keeps_the_old_one(tmp_path):
    code = ("import lara._core as c\n"
            "c.write_world_file('w.json', c.generate_world(c.WorldGeneratorParams(), 1))\n"
            "big = c.generate_world(c.WorldGeneratorParams(clutter=0.4), 2)\n"
            "try:\n    c.write_world_file('w.json', big)\nexcept RuntimeError as e:\n    print(e)\n")
    first = _python(code.split("big =")[0], tmp_path, 1 << 20)
    assert first.returncode == 0, first.stderr
    size = (tmp_path / "w.json").stat().st_size
    before = (tmp_path / "w.json").read_bytes()
    out = _python(code, tmp_path, size + 16)
    assert out.returncode == 0, out.stderr
    assert "w.json" in out.stdout and "File too large" in out.stdout, out.stdout + out.stderr
    assert (tmp_path / "w.json").read_bytes() == before
    assert _leftovers(tmp_path) == []


@pytest.mark.skipif(CLI is None, reason="the lara program is needed")
def test_a_run_beyond_the_limit_fails_with_one_line_and_whole_files(tmp_path):
    experiment = tmp_path / "exp.toml"
    experiment.write_text('[experiment]\ntrials = 200\nreplications = 4\n[problem]\nname = "double-integrator"\n'
                          '[agent]\nname = "lqr"\n[output]\nrecord = [1, 2, 3]\n')
    done = subprocess.run([CLI, "run", str(experiment), "-o", "out", "-q", "--jobs", "2"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300, preexec_fn=_limited(LIMIT))
    assert done.returncode == 1, done.stderr
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("lara: failed: cannot write"), done.stderr
    assert "File too large" in lines[0]
    # Every file that exists is whole: the manifest parses, and no temporary file is left.
    manifest = json.loads((tmp_path / "out" / "manifest.json").read_text())
    assert manifest["status"] in ("running", "interrupted")
    assert _leftovers(tmp_path / "out") == []
    # Without the limit, --resume finishes the run.
    again = subprocess.run([CLI, "run", str(experiment), "-o", "out", "-q", "--resume"], cwd=tmp_path,
                           capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    assert json.loads((tmp_path / "out" / "manifest.json").read_text())["status"] == "complete"


@pytest.mark.skipif(CLI is None, reason="the lara program is needed")
def test_a_trajectory_beyond_the_limit_keeps_the_old_one(tmp_path):
    (tmp_path / "t.csv").write_text("old\n")
    done = subprocess.run([CLI, "run", "double-integrator", "--trajectory", "t.csv"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300, preexec_fn=_limited(LIMIT))
    assert done.returncode == 1
    assert done.stderr.count("\n") == 1 and "t.csv" in done.stderr and "File too large" in done.stderr, done.stderr
    assert (tmp_path / "t.csv").read_text() == "old\n"
    assert _leftovers(tmp_path) == []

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


def test_a_wheel_without_extras_imports_runs_the_cli_and_names_missing_extras(tmp_path):
    """The package as a new user gets it: a wheel (built from the same persistent build tree as
    `pip install .`, so this is incremental) installed into a fresh venv with no extras."""
    import subprocess
    import sys
    import venv

    dist = tmp_path / "dist"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-build-isolation", "--no-deps", "-q", "-w", str(dist),
                    str(ROOT)], check=True)
    wheel = next(dist.glob("lara-*.whl"))
    env = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True).create(env)
    python, script = env / "bin" / "python", env / "bin" / "lara"
    subprocess.run([str(python), "-m", "pip", "install", "-q", "--disable-pip-version-check", str(wheel)], check=True)

    def run(*args, **kw):
        return subprocess.run([str(a) for a in args], capture_output=True, text=True, cwd=tmp_path, **kw)

    for module in ("gymnasium", "matplotlib", "pandas"):  # no extras came with it
        assert run(python, "-c", f"import {module}").returncode != 0
    assert run(python, "-c", "import lara; print(lara.__version__)").stdout.strip() == lara.__version__
    assert run(script, "--help").returncode == 0
    trial = run(script, "run", "double-integrator", "--agent", "lqr")
    assert trial.returncode == 0 and "cost: 1.439432" in trial.stdout
    assert "double-integrator" in run(python, "-m", "lara", "list").stdout
    # A missing extra is one line naming it, and the exit code of bad usage.
    plot = run(python, "-m", "lara.plot", "results/x")
    assert plot.returncode == 2
    assert plot.stderr.strip().splitlines() == ["lara.plot: error: lara.plot needs matplotlib: pip install 'lara[plot]'"]
    envs = run(python, "-c", "import lara.envs")
    assert envs.returncode != 0 and "lara.envs needs gymnasium: pip install 'lara[gym]'" in envs.stderr
    experiment = run(python, "-c", "import lara; lara.run_experiment('x.toml')")
    assert "lara.run_experiment needs pandas: pip install 'lara[analysis]'" in experiment.stderr

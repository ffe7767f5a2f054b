# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""The bad-input suite: every case runs in its own process with a timeout and must be rejected
with one clear line that names the field and the value. No crash, no hang, nothing silently
accepted.

* CLI cases run the ``lara`` program (LARA_CLI, else the installed console script): exit code 2
  for bad usage or input, 1 for a failed run, and one ``lara: error: ...``/``lara: failed: ...``
  line on stderr.
* Experiment-file cases write a TOML file (one mistake each) and run it through the CLI.
* Save-file cases write a valid save file with lara itself, damage it, and load it in Python.
* Python cases call the API; the exception type and its one-line message are checked.

All cases are started together at the first test (a few at a time) and each test reads its
case's outcome, so the suite costs about as much as its slowest processes."""
import concurrent.futures
import json
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

HERE = pathlib.Path(__file__).parent
CHILD = HERE / "bad_input_child.py"
TIMEOUT_S = 60


def _cli():
    if "LARA_CLI" in os.environ:
        return [os.environ["LARA_CLI"]]
    found = shutil.which("lara", path=str(pathlib.Path(sys.executable).parent))
    return [found] if found else [sys.executable, "-m", "lara"]


# ---- the cases ---------------------------------------------------------------------------------
# cli(name, args, code, *must_mention, files={name: text}) and py(name, code, error, *must_mention).

CASES = []


def cli(name, args, code, *mention, files=None):
    CASES.append(dict(kind="cli", name=name, args=args, code=code, mention=mention, files=files or {}))


def py(name, code, error, *mention):
    CASES.append(dict(kind="py", name=name, code=code, error=error, mention=mention))


# -- command line --
RUN = ["run", "double-integrator"]
for opt, value, shown in [
    ("--seed", "-1", "-1"), ("--seed", "abc", "abc"), ("--seed", "99999999999999999999999", "9999999999"),
    ("--seed", "1.5", "1.5"), ("--seed", "", "''"), ("--seed", "0x10", "0x10"), ("--seed", "1e3", "1e3"),
    ("--seed", " 7", "7"), ("--seed", "nan", "nan"), ("--seed", "9223372036854775808", "9223372036854775808"),
    ("--substeps", "0", "0"), ("--substeps", "-3", "-3"), ("--substeps", "2000000000", "2000000000"),
    ("--substeps", "1001", "1001"), ("--substeps", "x", "x"), ("--substeps", "99999999999", "99999999999"),
    ("--integrator", "rk5", "rk5"), ("--integrator", "", "''"), ("--preset", "nope", "preset"),
    ("--agent", "frobnicator", "frobnicator"), ("--agent", "", "''"), ("--agent", "x" * 100000, "bytes"),
]:
    cli(f"run {opt} {value[:20]!r}", RUN + [opt, value], 2, shown if shown != "''" else "")
for opt, value in [("--trials", "0"), ("--trials", "-1"), ("--trials", "1000001"), ("--trials", "ten"),
                   ("--replications", "0"), ("--replications", "100001"), ("--replications", "2.5"),
                   ("--jobs", "0"), ("--jobs", "257"), ("--jobs", "100000"), ("--jobs", "-4"), ("--jobs", "many")]:
    cli(f"run file {opt} {value}", ["run", "exp.toml", opt, value, "-o", "out"], 2, opt, value,
        files={"exp.toml": '[problem]\nname = "double-integrator"\n[agent]\nname = "lqr"\n'})
cli("unknown command", ["frobnicate"], 2, "frobnicate")
cli("unknown command, 100 kB", ["f" * 100_000], 2, "bytes")  # one argument may hold 128 KiB
cli("unknown command, non-UTF-8", [b"\xff\xfe".decode("latin-1")], 2, "unknown command")
cli("no command", [], 2, "subcommand")
cli("unknown option", ["run", "double-integrator", "--frob"], 2, "--frob")
cli("run without target", ["run"], 2, "target")
cli("unknown problem", ["run", "frobnication"], 2, "frobnication")
cli("unknown problem, 100 kB name", ["run", "p" * 100_000], 2, "bytes")
cli("problem name with newline", ["run", "double\nintegrator"], 2, "double\\nintegrator")
cli("agent that does not apply", ["run", "pendulum", "--agent", "lqr"], 2, "lqr")
cli("missing experiment file", ["run", "missing.toml"], 2, "missing.toml")
cli("directory named .toml", ["run", "dir.toml"], 2, "dir.toml", "regular file", files={"dir.toml/": ""})
cli("list unknown registry", ["list", "frobs"], 2, "frobs")
cli("show unknown entry", ["show", "frob"], 2, "frob")
cli("show missing folder", ["show", "no/such/folder"], 2, "no/such/folder")
cli("show folder without summary", ["show", "empty/"], 2, "summary.csv", files={"empty/": ""})
cli("show file, not folder", ["show", "f/x.txt"], 2, "x.txt", files={"f/x.txt": "hi"})
cli("resume without earlier run", ["run", "exp.toml", "--resume", "-o", "fresh"], 2, "--resume",
    files={"exp.toml": '[problem]\nname = "double-integrator"\n[agent]\nname = "lqr"\n'})
cli("trajectory into missing folder", RUN + ["--trajectory", "no/such/dir/t.csv"], 1, "t.csv")
cli("out folder is a file", ["run", "exp.toml", "-o", "file.txt", "-q"], 1, "file.txt",
    files={"exp.toml": '[problem]\nname = "double-integrator"\n[agent]\nname = "lqr"\n', "file.txt": "x"})

# -- experiment files: one mistake each, run through the CLI --
def toml(experiment="", problem='name = "double-integrator"', agent='name = "lqr"', extra=""):
    return f"[experiment]\ntrials = 2\n{experiment}\n[problem]\n{problem}\n[agent]\n{agent}\n{extra}"


SARSA = 'name = "sarsa"'
EXPERIMENT_FILES = [
    ("trials zero", toml("replications = 0"), "replications", "0"),
    ("trials string", toml('seed = "one"'), "seed"),
    ("seed negative", toml("seed = -5"), "seed", "-5"),
    ("seed float", toml("seed = 1.5"), "seed"),
    ("seed beyond int64", toml("seed = 99999999999999999999"), "99999999999999999999"),
    ("replications huge", toml("replications = 100001"), "replications", "100001"),
    ("unknown experiment key", toml("trails = 3"), "trails"),
    ("duplicate key", toml("seed = 1\nseed = 2"), "seed"),
    ("unknown table", toml(extra="[frob]\nx = 1"), "frob"),
    ("unknown problem", toml(problem='name = "frob"'), "frob"),
    ("problem name missing", toml(problem='mass = 1.0'), "name"),
    ("problem name number", toml(problem='name = 5'), "name"),
    ("mass zero", toml(problem='name = "double-integrator"\nmass = 0.0'), "mass", "0"),
    ("mass negative", toml(problem='name = "double-integrator"\nmass = -1.0'), "mass", "-1"),
    ("mass nan", toml(problem='name = "double-integrator"\nmass = nan'), "mass", "nan"),
    ("mass inf", toml(problem='name = "double-integrator"\nmass = inf'), "mass", "inf"),
    ("mass string", toml(problem='name = "double-integrator"\nmass = "heavy"'), "mass"),
    ("mass array", toml(problem='name = "double-integrator"\nmass = [1.0]'), "mass"),
    ("substeps huge", toml(problem='name = "double-integrator"\nsubsteps = 2000000000'), "substeps", "2000000000"),
    ("substeps zero", toml(problem='name = "double-integrator"\nsubsteps = 0'), "substeps", "0"),
    ("substeps float", toml(problem='name = "double-integrator"\nsubsteps = 2.5'), "substeps"),
    ("integrator unknown", toml(problem='name = "double-integrator"\nintegrator = "rk5"'), "integrator", "rk5"),
    ("decision interval zero", toml(problem='name = "double-integrator"\ndecision_interval = 0.0'),
     "decision_interval", "0"),
    ("start wrong length", toml(problem='name = "double-integrator"\nstart = [1.0]'), "start"),
    ("start with nan", toml(problem='name = "double-integrator"\nstart = [nan, 0.0]'), "start", "nan"),
    ("start string entries", toml(problem='name = "double-integrator"\nstart = ["a", "b"]'), "start"),
    ("time limit zero", toml(problem='name = "double-integrator"\ntime_limit = 0'), "time_limit", "0"),
    ("unknown problem key", toml(problem='name = "double-integrator"\nmas = 1.0'), "mas"),
    ("preset unknown", toml(problem='name = "pendulum"\npreset = "moon"', agent='name = "zero"'), "moon"),
    ("pendulum max torque negative", toml(problem='name = "pendulum"\nmax_torque = -1.0', agent='name = "zero"'),
     "max_torque", "-1"),
    ("sensor keep empty", toml(problem='name = "double-integrator"\nsensor = {keep = [], noise = [0.1]}'), "keep"),
    ("sensor noise negative", toml(problem='name = "double-integrator"\nsensor = {keep = [0], noise = [-0.1]}'),
     "noise", "-0.1"),
    ("rover world file missing", toml(problem='name = "rover-navigation"\nworld_file = "no-such-world.json"',
                                      agent='name = "motor-schemas"'), "no-such-world.json"),
    ("unknown agent", toml(agent='name = "frob"'), "frob"),
    ("agent not applicable", toml(problem='name = "pendulum"', agent='name = "lqr"'), "lqr"),
    ("alpha zero", toml(agent=SARSA + "\nalpha = 0.0"), "alpha", "0"),
    ("alpha above one", toml(agent=SARSA + "\nalpha = 1.5"), "alpha", "1.5"),
    ("alpha nan", toml(agent=SARSA + "\nalpha = nan"), "alpha", "nan"),
    ("gamma negative", toml(agent=SARSA + "\ngamma = -0.1"), "gamma", "-0.1"),
    ("lambda two", toml(agent=SARSA + "\nlambda = 2.0"), "lambda", "2"),
    ("traces unknown", toml(agent=SARSA + '\ntraces = "dutch"'), "traces", "dutch"),
    ("trace cutoff one", toml(agent=SARSA + "\ntrace_cutoff = 1.0"), "trace_cutoff", "1"),
    ("search count zero", toml(agent=SARSA + "\nsearch = {count = 0}"), "count", "0"),
    ("search count huge", toml(agent=SARSA + "\nsearch = {count = 100001}"), "count", "100001"),
    ("exploration unknown", toml(agent=SARSA + '\nsearch = {exploration = "curious"}'), "exploration", "curious"),
    ("epsilon above one", toml(agent=SARSA + "\nsearch = {epsilon = 1.5}"), "epsilon", "1.5"),
    ("temperature zero", toml(agent=SARSA + "\nsearch = {temperature = 0.0}"), "temperature", "0"),
    ("approximator unknown kind", toml(agent=SARSA + '\napproximator = {kind = "neural"}'), "neural"),
    ("approximator kind a number", toml(agent=SARSA + "\napproximator = {kind = 5}"), "kind"),
    ("cmac tilings zero", toml(agent=SARSA + '\napproximator = {kind = "cmac", tilings = 0}'), "tilings", "0"),
    ("cmac resolution wrong length", toml(agent=SARSA + '\napproximator = {kind = "cmac", resolution = [8, 8]}'),
     "resolution"),
    ("cmac resolution zero", toml(agent=SARSA + '\napproximator = {kind = "cmac", resolution = [0, 8, 8]}'),
     "resolution", "0"),
    ("instance max cases zero", toml(agent=SARSA + '\napproximator = {kind = "instance-based", max_cases = 0}'),
     "max_cases", "0"),
    ("instance max cases beyond 2^31", toml(agent=SARSA + '\napproximator = {kind = "instance-based", '
                                              'max_cases = 2147483648}'), "max_cases", "2147483648"),
    ("instance sigma negative", toml(agent=SARSA + '\napproximator = {kind = "instance-based", sigma = -1.0}'),
     "sigma", "-1"),
    ("case-based k zero", toml(agent=SARSA + '\napproximator = {kind = "case-based", k = 0}'), "k", "0"),
    ("lookup resolution empty", toml(agent=SARSA + '\napproximator = {kind = "lookup-table", resolution = []}'),
     "resolution"),
    ("skewing unknown kind", toml(agent=SARSA + '\napproximator = {kind = "cmac", skewing = {kind = "wobbly"}}'),
     "wobbly"),
    ("skewing strength zero", toml(agent=SARSA + '\napproximator = {kind = "cmac", skewing = {kind = "power", '
                                      'strength = [0.0, 1.0, 1.0]}}'), "strength"),
    ("perception unknown", toml(agent='name = "lqr"\nperception = {kind = "psychic"}'), "psychic"),
    ("observer gain negative", toml(problem='name = "double-integrator"\nsensor = {keep = [0], noise = [0.01]}',
                                    agent='name = "lqr"\nperception = {kind = "observer", gain = [-1.0, 0.0]}'),
     "observer", "spectral radius"),
    ("lookahead horizon zero", toml(agent='name = "lookahead"\nhorizon = 0'), "horizon", "0"),
    ("output record beyond trials", toml(extra="[output]\nrecord = [5]"), "record", "5"),
    ("output value_map one entry", toml(extra="[output]\nvalue_map = [41]"), "value_map"),
    ("output value_map huge", toml(extra="[output]\nvalue_map = [100000, 41]"), "value_map", "100000"),
    ("output directory number", toml(extra="[output]\ndirectory = 5"), "directory"),
    ("TOML syntax error", "[experiment\ntrials = 2\n", "exp.toml"),
    ("TOML unterminated string", '[problem]\nname = "double-integrator\n', "exp.toml"),
    ("TOML bare key garbage", "[problem]\n= 5\n", "exp.toml"),
    ("empty file", "", "name"),
    ("binary garbage", bytes(range(256)) * 8, "exp.toml"),
    ("non-UTF-8 string", b'[problem]\nname = "double-\xff-integrator"\n[agent]\nname = "lqr"\n', "exp.toml"),
    ("NUL in file", b'[problem]\nname = "double-integrator"\x00\n', "exp.toml"),
    ("1 MiB key", toml(problem='name = "double-integrator"\n' + "k" * (1 << 20) + " = 1"), "bytes"),
    ("1 MiB value", toml(problem='name = "' + "v" * (1 << 20) + '"'), "bytes"),
    ("table as value", toml(problem='name = "double-integrator"\nmass = {x = 1}'), "mass"),
    ("deeply nested arrays", toml(problem='name = "double-integrator"\nstart = ' + "[" * 500 + "]" * 500),
     "exp.toml:", "nested"),
]
for name, text, *mention in EXPERIMENT_FILES:
    cli(f"file: {name}", ["run", "exp.toml", "-q", "-o", "out"], 2, *mention, files={"exp.toml": text})

# -- save files: written by lara, damaged, loaded --
MAKERS = {
    "cmac": ("lara.Cmac(lara.BoxSpace([0.0, 0.0], [1.0, 1.0]), lara.TileCoderParams(tilings=4, resolution=[4]))",
             "Cmac"),
    "lookup": ("lara.LookupTable(lara.BoxSpace([0.0, 0.0], [1.0, 1.0]), lara.LookupTableParams(resolution=[3, 3]))",
               "LookupTable"),
    "instance": ("lara.InstanceBased(lara.BoxSpace([0.0, 0.0], [1.0, 1.0]), lara.InstanceBasedParams(k=2))",
                 "InstanceBased"),
    "case": ("lara.CaseBased(lara.BoxSpace([0.0, 0.0], [1.0, 1.0]), lara.CaseBasedParams(cases=5, k=2))",
             "CaseBased"),
    "memory": ("lara.CaseMemory(2)", "CaseMemory"),
    "sarsa": ("lara.make_agent('sarsa', lara.make_problem('double-integrator'))", "SarsaAgent"),
    "dual": ("lara.make_agent('dual', lara.make_problem('double-integrator-unknown-mass'))", "DualAgent"),
}
FILL = {
    "memory": "obj.insert_many(np.arange(20), np.random.default_rng(1).random((20, 2)))",
    "cmac": "obj.update(obj.active_set([0.5, 0.5])[0], obj.active_set([0.5, 0.5])[1], 1.0)",
}
DAMAGE = [
    ("truncated to 0", "b = b[:0]"),
    ("truncated to 7", "b = b[:7]"),
    ("truncated half", "b = b[:len(b) // 2]"),
    ("last byte cut", "b = b[:-1]"),
    ("byte appended", "b = b + b'x'"),
    ("checksum flipped", "b = b[:-1] + bytes([b[-1] ^ 1])"),
    ("magic wrong", "b = b'LARAbiX\\0' + b[8:]"),
    ("container version 99", "b = b[:8] + (99).to_bytes(4, 'little') + b[12:]"),
    ("kind non-UTF-8", "b = b[:16] + b'\\xff' + b[17:]"),
    ("kind length huge", "b = b[:12] + (0xFFFFFFF0).to_bytes(4, 'little') + b[16:]"),
    ("payload length huge", "n = int.from_bytes(b[12:16], 'little'); b = b[:20 + n] + (2**62).to_bytes(8, 'little') + b[28 + n:]"),
    ("middle bit flipped", "b = b[:len(b) // 2] + bytes([b[len(b) // 2] ^ 0x40]) + b[len(b) // 2 + 1:]"),
]
for kind, (make, cls) in MAKERS.items():
    fill = FILL.get(kind, "")
    for dname, damage in DAMAGE:
        load = (f"lara.{cls}.from_bytes(b)" if kind == "memory"
                else f"obj.from_bytes(b)")
        code = f"obj = {make}\n{fill}\nb = obj.to_bytes()\n{damage}\n{load}"
        py(f"save {kind}: {dname}", code, "RuntimeError", "")
py("save: load a missing file", "lara.CaseMemory(2).load('no/such/file.bin')", "RuntimeError", "no/such/file.bin")
py("save: load a directory", "os.makedirs('d', exist_ok=True); lara.CaseMemory(2).load('d')", "RuntimeError", "d")
py("save: another kind's file", "b = lara.CaseMemory(2).to_bytes(); "
   "lara.Cmac(lara.BoxSpace([0.0], [1.0]), lara.TileCoderParams(tilings=2, resolution=[4])).from_bytes(b)",
   "RuntimeError", "case-memory")
py("save: another shape", "a = lara.Cmac(lara.BoxSpace([0.0], [1.0]), lara.TileCoderParams(tilings=2, resolution=[4]))\n"
   "b = lara.Cmac(lara.BoxSpace([0.0], [1.0]), lara.TileCoderParams(tilings=4, resolution=[4]))\n"
   "b.from_bytes(a.to_bytes())", "RuntimeError", "tilings")
py("save: bytes of wrong type", "lara.CaseMemory.from_bytes('text')", "TypeError", "data")

# -- Python API --
DI = "env = lara.DoubleIntegrator(); env.reset(np.array([0.0, 0.0]))\n"
BOX = "box = lara.BoxSpace([0.0, 0.0], [1.0, 1.0])\n"
MEM = "m = lara.CaseMemory(2); m.insert_many(np.arange(100), np.random.default_rng(0).random((100, 2)))\n"
CMAC = BOX + "c = lara.Cmac(box, lara.TileCoderParams(tilings=4, resolution=[4]))\n"
for name, code, error, *mention in [
    ("step complex action", DI + "env.step(np.array([1 + 2j]))", "TypeError", "u", "complex"),
    ("step complex list", DI + "env.step([1j])", "TypeError", "u", "complex"),
    ("step string", DI + "env.step('abc')", "TypeError", "u", "'abc'"),
    ("step None", DI + "env.step(None)", "TypeError", "u", "None"),
    ("step wrong length", DI + "env.step(np.array([0.1, 0.2]))", "ValueError", "action", "1"),
    ("step nan", DI + "env.step(np.array([np.nan]))", "ValueError", "action", "nan"),
    ("step inf", DI + "env.step(np.array([np.inf]))", "ValueError", "action", "inf"),
    ("step object array", DI + "env.step(np.array([object()]))", "TypeError", "u"),
    ("step 2-D", DI + "env.step(np.zeros((1, 1, 1)))", "TypeError", "u"),
    ("reset wrong length", DI + "env.reset(np.array([0.0]))", "ValueError", "state", "1"),
    ("reset nan", DI + "env.reset(np.array([np.nan, 0.0]))", "ValueError", "state", "nan"),
    ("reset seed negative", DI + "env.reset(np.array([0.0, 0.0]), seed=-1)", "TypeError", "seed", "-1"),
    ("reset seed beyond 64 bits", DI + "env.reset(np.array([0.0, 0.0]), seed=2**64)", "TypeError", "seed"),
    ("step overflows", DI + "env.reset(np.array([1.7e308, 1.7e308])); env.step(np.array([0.0]))", "ValueError",
     "state", "inf"),
    ("pendulum step string", "p = lara.Pendulum(); p.reset(np.array([0.0, 0.0])); p.step('x')", "TypeError", "u"),
    ("pendulum step complex", "p = lara.Pendulum(); p.reset(np.array([0.0, 0.0])); p.step([2j])", "TypeError",
     "complex"),
    ("step_into output read-only", DI + "o = np.zeros(2); o.flags.writeable = False; env.step_into(np.zeros(1), o)",
     "ValueError", "out", "writeable"),
    ("step_into output float32", DI + "env.step_into(np.zeros(1), np.zeros(2, np.float32))", "TypeError", "out"),
    ("step_into output wrong length", DI + "env.step_into(np.zeros(1), np.zeros(3))", "ValueError", "out", "3"),
    ("DoubleIntegratorParams mass zero", "lara.DoubleIntegratorParams(mass=0.0)", "ValueError", "mass", "0"),
    ("DoubleIntegratorParams mass string", "lara.DoubleIntegratorParams(mass='x')", "TypeError", "mass", "'x'"),
    ("DoubleIntegratorParams unknown keyword", "lara.DoubleIntegratorParams(mas=1.0)", "TypeError", "mas"),
    ("DoubleIntegratorParams substeps huge", "lara.DoubleIntegratorParams(substeps=2_000_000_000)", "ValueError",
     "substeps", "2000000000"),
    ("DoubleIntegratorParams substeps set huge", "p = lara.DoubleIntegratorParams(); p.substeps = 10**12",
     "TypeError", "substeps", "1000000000000"),
    ("DoubleIntegratorParams substeps set 1001", "p = lara.DoubleIntegratorParams(); p.substeps = 1001",
     "ValueError", "substeps", "1001"),
    ("DoubleIntegratorParams mass set nan", "p = lara.DoubleIntegratorParams(); p.mass = float('nan')",
     "ValueError", "mass", "nan"),
    ("DoubleIntegrator with bad params object", "lara.DoubleIntegrator(params=5)", "TypeError", "params"),
    ("SarsaParams alpha zero", "lara.SarsaParams(alpha=0.0)", "ValueError", "alpha", "0"),
    ("SarsaParams alpha complex", "lara.SarsaParams(alpha=1j)", "TypeError", "alpha", "1j"),
    ("SarsaParams lambda negative", "lara.SarsaParams(lambda_=-0.5)", "ValueError", "lambda"),
    ("TileCoderParams tilings zero", "lara.TileCoderParams(tilings=0)", "ValueError", "tilings", "0"),
    ("TileCoderParams resolution empty", "lara.TileCoderParams(resolution=[])", "ValueError", "resolution"),
    ("TileCoderParams resolution negative", "lara.TileCoderParams(resolution=[-4])", "ValueError", "resolution"),
    ("InstanceBasedParams max_cases 2^31", "lara.InstanceBasedParams(max_cases=2**31)", "ValueError",
     "max_cases", "2147483648"),
    ("CaseBasedParams k zero", "lara.CaseBasedParams(k=0)", "ValueError", "k", "0"),
    ("Rng below zero", "lara.Rng(1).below(0)", "ValueError", "n", "0"),
    ("Rng seed negative", "lara.Rng(-1)", "TypeError", "seed", "-1"),
    ("Rng seed string", "lara.Rng('seed')", "TypeError", "seed", "'seed'"),
    ("Rng uniform nan bounds", "lara.Rng(1).uniform(float('nan'), 1.0)", "ValueError", "nan"),
    ("BoxSpace low above high", "lara.BoxSpace([1.0], [0.0])", "ValueError", "low", "1"),
    ("BoxSpace nan bound", "lara.BoxSpace([float('nan')], [1.0])", "ValueError", "nan"),
    ("BoxSpace lengths differ", "lara.BoxSpace([0.0, 0.0], [1.0])", "ValueError", "2"),
    ("BoxSpace names wrong count", "lara.BoxSpace([0.0], [1.0], ['a', 'b'])", "ValueError", "names"),
    ("BoxSpace complex", "lara.BoxSpace([0j], [1.0])", "TypeError", "complex"),
    ("BoxSpace clamp wrong length", BOX + "box.clamp(np.zeros(3))", "ValueError", "3"),
    ("BoxSpace validate nan", BOX + "box.validate(np.array([np.nan, 0.0]))", "ValueError", "nan"),
    ("CaseMemory dim zero", "lara.CaseMemory(0)", "ValueError", "dim", "0"),
    ("CaseMemory dim negative", "lara.CaseMemory(-2)", "ValueError", "dim", "-2"),
    ("CaseMemory leaf_size negative", "lara.CaseMemory(3, leaf_size=-1)", "TypeError", "leaf_size", "-1"),
    ("CaseMemory leaf_size zero", "lara.CaseMemory(3, leaf_size=0)", "ValueError", "leaf_size", "0"),
    ("CaseMemory balance nan", "lara.CaseMemory(3, balance=float('nan'))", "ValueError", "balance", "nan"),
    ("CaseMemory dim string", "lara.CaseMemory('3')", "TypeError", "dim", "'3'"),
    ("insert id 2^63", "lara.CaseMemory(2).insert(2**63, np.zeros(2))", "TypeError", "id", "9223372036854775808"),
    ("insert id negative", "lara.CaseMemory(2).insert(-1, np.zeros(2))", "ValueError", "id", "-1"),
    ("insert wrong dimension", "lara.CaseMemory(2).insert(1, np.zeros(3))", "ValueError", "point", "3"),
    ("insert nan", "lara.CaseMemory(2).insert(1, np.array([np.nan, 0.0]))", "ValueError", "point", "nan"),
    ("insert inf", "lara.CaseMemory(2).insert(1, np.array([0.0, np.inf]))", "ValueError", "point", "inf"),
    ("insert duplicate id", "m = lara.CaseMemory(2); m.insert(1, np.zeros(2)); m.insert(1, np.ones(2))",
     "ValueError", "1"),
    ("insert complex point", "lara.CaseMemory(2).insert(1, np.array([1j, 0]))", "ValueError", "point", "complex"),
    ("insert string point", "lara.CaseMemory(2).insert(1, 'ab')", "ValueError", "point"),
    ("insert_many lengths differ", "lara.CaseMemory(2).insert_many(np.arange(3), np.zeros((2, 2)))", "ValueError",
     "3"),
    ("insert_many float ids", "lara.CaseMemory(2).insert_many(np.array([0.5]), np.zeros((1, 2)))", "ValueError",
     "ids"),
    ("remove missing id", "lara.CaseMemory(2).remove(5)", "ValueError", "5"),
    ("move missing id", "lara.CaseMemory(2).move(5, np.zeros(2))", "ValueError", "5"),
    ("point missing id", "lara.CaseMemory(2).point(5)", "ValueError", "5"),
    ("k_nearest k zero", MEM + "m.k_nearest(np.zeros(2), 0)", "ValueError", "k", "0"),
    ("k_nearest k negative", MEM + "m.k_nearest(np.zeros(2), -1)", "ValueError", "k", "-1"),
    ("k_nearest wrong dimension", MEM + "m.k_nearest(np.zeros(3), 1)", "ValueError", "queries", "3"),
    ("k_nearest nan query", MEM + "m.k_nearest(np.array([np.nan, 0.0]), 1)", "ValueError", "nan"),
    ("k_nearest workers 20000", MEM + "m.k_nearest(np.zeros((100000, 2)), 1, workers=20000)", "ValueError",
     "workers", "20000"),
    ("k_nearest workers zero", MEM + "m.k_nearest(np.zeros((10, 2)), 1, workers=0)", "ValueError", "workers", "0"),
    ("radius_search workers 10^6", MEM + "m.radius_search(np.zeros((100000, 2)), 0.1, workers=10**6)",
     "ValueError", "workers", "1000000"),
    ("radius_search negative radius", MEM + "m.radius_search(np.zeros(2), -1.0)", "ValueError", "radius", "-1"),
    ("radius_search nan radius", MEM + "m.radius_search(np.zeros(2), float('nan'))", "ValueError", "radius", "nan"),
    ("Cmac update 1e308 twice", CMAC + "s = c.active_set([0.5, 0.5])\nfor _ in range(3): c.update(s[0], s[1], 1e308)",
     "ValueError", "inf"),
    ("Cmac update nan", CMAC + "s = c.active_set([0.5, 0.5]); c.update(s[0], s[1], float('nan'))", "ValueError",
     "alpha_delta", "nan"),
    ("Cmac update index out of range", CMAC + "c.update(np.array([10**6]), np.array([1.0]), 0.1)", "ValueError",
     "1000000"),
    ("Cmac update negative index", CMAC + "c.update(np.array([-1]), np.array([1.0]), 0.1)", "ValueError", "-1"),
    ("Cmac predict wrong dimension", CMAC + "c.predict(np.zeros(3))", "ValueError", "3"),
    ("Cmac predict nan", CMAC + "c.predict(np.array([np.nan, 0.5]))", "ValueError", "nan"),
    ("Cmac predict string", CMAC + "c.predict('ab')", "ValueError", "q"),
    ("Cmac bounds not a BoxSpace", "lara.Cmac([0, 1], lara.TileCoderParams())", "TypeError", "bounds"),
    ("Cmac resolution does not match", BOX + "lara.Cmac(box, lara.TileCoderParams(resolution=[4, 4, 4]))",
     "ValueError", "resolution"),
    ("Cmac parameter index beyond", CMAC + "c.parameter(10**9)", "ValueError", "1000000000"),
    ("Cmac save into missing folder", CMAC + "c.save('no/such/dir/c.bin')", "RuntimeError", "c.bin"),
    ("LookupTable update 1e308", BOX + "t = lara.LookupTable(box, lara.LookupTableParams(resolution=[3, 3]))\n"
     "s = t.active_set([0.5, 0.5])\nfor _ in range(3): t.update(s[0], s[1], 1.5e308)", "ValueError", "inf"),
    ("InstanceBased update 1e308", BOX + "t = lara.InstanceBased(box, lara.InstanceBasedParams(k=2))\n"
     "t.visit([0.5, 0.5]); s = t.active_set([0.5, 0.5])\nfor _ in range(3): t.update(s[0], s[1], 1.5e308)",
     "ValueError", "inf"),
    ("make_problem unknown", "lara.make_problem('frob')", "ValueError", "frob"),
    ("make_problem bad param", "lara.make_problem('double-integrator', mass=-1.0)", "ValueError", "mass", "-1"),
    ("make_problem unknown param", "lara.make_problem('double-integrator', mas=1.0)", "ValueError", "mas"),
    ("make_problem param type", "lara.make_problem('double-integrator', mass='x')", "ValueError", "mass"),
    ("make_agent unknown", "lara.make_agent('frob', lara.make_problem('double-integrator'))", "ValueError", "frob"),
    ("make_agent not applicable", "lara.make_agent('lqr', lara.make_problem('pendulum'))", "ValueError", "lqr"),
    ("make_agent bad param", "lara.make_agent('sarsa', lara.make_problem('double-integrator'), alpha=7.0)",
     "ValueError", "alpha", "7"),
    ("run_trial substeps huge", "lara.run_trial('double-integrator', 'lqr', substeps=2_000_000_000)",
     "ValueError", "substeps", "2000000000"),
    ("run_trial seed negative", "lara.run_trial('double-integrator', 'lqr', seed=-1)", "TypeError", "seed"),
    ("run_trial unknown integrator", "lara.run_trial('double-integrator', 'lqr', integrator='rk5')",
     "ValueError", "integrator", "rk5"),
    ("run_experiment jobs 5000", "lara.run_experiment({'problem': {'name': 'double-integrator'}, "
     "'agent': {'name': 'lqr'}}, out='o', jobs=5000)", "ValueError", "jobs", "5000"),
    ("run_experiment jobs negative", "lara.run_experiment({'problem': {'name': 'double-integrator'}, "
     "'agent': {'name': 'lqr'}}, out='o', jobs=-1)", "ValueError", "jobs", "-1"),
    ("run_experiment trials zero", "lara.run_experiment({'problem': {'name': 'double-integrator'}, "
     "'agent': {'name': 'lqr'}}, out='o', trials=0)", "ValueError", "trials", "0"),
    ("run_experiment replications huge", "lara.run_experiment({'problem': {'name': 'double-integrator'}, "
     "'agent': {'name': 'lqr'}}, out='o', replications=10**6)", "ValueError", "replications", "1000000"),
    ("run_experiment seed beyond 64 bits", "lara.run_experiment({'problem': {'name': 'double-integrator'}, "
     "'agent': {'name': 'lqr'}}, out='o', seed=10**20)", "TypeError", "seed"),
    ("run_experiment missing file", "lara.run_experiment('no-such.toml')", "ValueError", "no-such.toml"),
    ("run_experiment unknown key", "lara.run_experiment({'problem': {'name': 'double-integrator', 'mas': 1}, "
     "'agent': {'name': 'lqr'}}, out='o')", "ValueError", "mas"),
    ("agent step before start", "a = lara.make_agent('sarsa', lara.make_problem('double-integrator'))\n"
     "a.step(0.0, np.zeros(2))", "ValueError", "step() before start()"),
    ("agent start wrong dimension", "a = lara.make_agent('sarsa', lara.make_problem('double-integrator'))\n"
     "a.start(np.zeros(5))", "ValueError", "5"),
    ("agent step nan reward", "a = lara.make_agent('sarsa', lara.make_problem('double-integrator'))\n"
     "a.start(np.zeros(2)); a.step(float('nan'), np.zeros(2))", "ValueError", "reward", "nan"),
    ("agent step string reward", "a = lara.make_agent('sarsa', lara.make_problem('double-integrator'))\n"
     "a.start(np.zeros(2)); a.step('r', np.zeros(2))", "TypeError", "reward", "'r'"),
    ("agent load missing", "lara.make_agent('sarsa', lara.make_problem('double-integrator')).load('nope.bin')",
     "RuntimeError", "nope.bin"),
    ("task reward wrong length", "t = lara.make_problem('double-integrator').task\n"
     "t.reward(np.zeros(3), np.zeros(1), np.zeros(2))", "ValueError", "x", "3"),
    ("gym make bad preset", "import gymnasium, lara.envs; gymnasium.make('lara/Pendulum-v0', preset='moon')", "ValueError",
     "moon"),
    ("gym step wrong shape", "import gymnasium, lara.envs; e = gymnasium.make('lara/DoubleIntegrator-v0'); e.reset(seed=1)\n"
     "e.step(np.zeros(3))", "ValueError", "3"),
    ("gym step nan", "import gymnasium, lara.envs; e = gymnasium.make('lara/DoubleIntegrator-v0'); e.reset(seed=1)\n"
     "e.step(np.array([np.nan]))", "ValueError", "nan"),
    ("gym reset seed negative", "import gymnasium, lara.envs; e = gymnasium.make('lara/DoubleIntegrator-v0')\n"
     "e.reset(seed=-1)", "Error", "-1"),  # gymnasium.error.Error, raised by Gymnasium's own seeding
    ("pickle truncated", "p = pickle.dumps(lara.SarsaParams())\npickle.loads(p[:len(p) // 2])",
     "UnpicklingError", ""),
    ("world from bad JSON", "import lara._core as c; c.world_from_json('{not json')", "RuntimeError", "JSON"),
    ("world file missing", "import lara._core as c; c.read_world_file('no-such-world.json')", "RuntimeError",
     "no-such-world.json"),
]:
    py(f"python: {name}", code, error, *mention)


# ---- running them ------------------------------------------------------------------------------

def _write_files(folder, files):
    for rel, content in files.items():
        path = folder / rel
        if rel.endswith("/"):
            path.mkdir(parents=True, exist_ok=True)
            continue
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content)


def _run(case, folder):
    folder.mkdir(parents=True, exist_ok=True)
    if case["kind"] == "cli":
        _write_files(folder, case["files"])
        command = _cli() + case["args"]
    else:
        command = [sys.executable, str(CHILD), case["code"]]
    try:
        done = subprocess.run(command, cwd=folder, capture_output=True, timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return {"hang": True}
    return {"rc": done.returncode, "stdout": done.stdout.decode("utf-8", "replace"),
            "stderr": done.stderr.decode("utf-8", "replace")}


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory):
    root = tmp_path_factory.mktemp("bad-input")
    with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
        futures = {i: pool.submit(_run, case, root / f"case-{i}") for i, case in enumerate(CASES)}
        return {i: f.result() for i, f in futures.items()}


def test_the_suite_is_large_enough():
    kinds = {k: sum(c["kind"] == k for c in CASES) for k in ("cli", "py")}
    assert len(CASES) >= 250, kinds
    assert len({c["name"] for c in CASES}) == len(CASES), "case names must be unique"


@pytest.mark.parametrize("index", range(len(CASES)), ids=[c["name"] for c in CASES])
def test_bad_input_is_rejected_in_one_clear_line(outcomes, index):
    case, out = CASES[index], outcomes[index]
    assert not out.get("hang"), f"hung for {TIMEOUT_S} s"
    assert out["rc"] >= 0, f"crashed with signal {-out['rc']}: {out['stderr'][-500:]}"
    if case["kind"] == "cli":
        lines = out["stderr"].splitlines()
        assert out["rc"] == case["code"], f"exit code {out['rc']}, expected {case['code']}: {out['stderr'][:500]}"
        assert len(lines) == 1, f"expected one line on stderr, got {len(lines)}: {out['stderr'][:500]}"
        line = lines[0]
        assert line.startswith("lara: error: " if case["code"] == 2 else "lara: failed: "), line
        message = line
    else:
        assert out["rc"] == 0, f"the child failed: {out['stderr'][-500:]}"
        result = json.loads(out["stdout"].strip().splitlines()[-1])
        assert not result.get("accepted"), "silently accepted"
        assert result["raised"] == case["error"], f"{result['raised']}: {result['message']}"
        message = result["message"]
        assert "\n" not in message, f"several lines: {message!r}"
    assert len(message) <= 700, f"{len(message)} characters"
    for word in case["mention"]:
        assert word in message, f"{word!r} not in {message!r}"

# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Runs one bad-input case of test_bad_input.py in its own process: executes the code given as
argv[1] and prints one JSON line, {"raised": type, "message": text} or {"accepted": true}.
A crash shows as the process dying; a hang as the parent's timeout."""
import json
import sys

code = sys.argv[1]
scope = {"__name__": "__bad_input__"}
try:
    exec("import lara, numpy as np, pickle, os, pathlib\n" + code, scope)
except Exception as e:  # the case is meant to raise; which type and message is the parent's check
    print(json.dumps({"raised": type(e).__name__, "message": str(e)}))
else:
    print(json.dumps({"accepted": True}))

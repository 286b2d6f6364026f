#!/usr/bin/env python3
"""Runs a command that must fail cleanly: non-zero exit (not a signal), exactly one line on
stderr, containing every given word. Usage: expect_error.py WORD[,WORD...] -- COMMAND..."""
import subprocess
import sys

sep = sys.argv.index('--')
words = [w for w in sys.argv[1].split(',') if w] if sep > 1 else []
proc = subprocess.run(sys.argv[sep + 1:], capture_output=True, text=True, timeout=300)
lines = [l for l in proc.stderr.splitlines() if l.strip()]
problems = []
if proc.returncode <= 0:
    problems.append(f"exit code {proc.returncode} (want > 0, no signal)")
if len(lines) != 1:
    problems.append(f"{len(lines)} stderr lines (want 1)")
for w in words:
    if w not in proc.stderr:
        problems.append(f"'{w}' not in the message")
print(proc.stderr.strip())
if problems:
    print("expect_error: " + "; ".join(problems))
    sys.exit(1)

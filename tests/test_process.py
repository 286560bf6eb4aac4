"""What the ptr process itself is like: its threads."""
from __future__ import annotations

import os
import subprocess
import sys


def test_ptr_runs_numpys_blas_on_one_thread_unless_told_otherwise():
    """runtime/cli.py: OpenBLAS's worker threads spin after numpy is imported, and our
    matrices never need them; a person's own OPENBLAS_NUM_THREADS is kept."""
    code = ("import os\nfrom pointing.runtime import cli\nimport numpy\n"
            "print(os.environ['OPENBLAS_NUM_THREADS'], len(os.listdir('/proc/self/task')))\n")
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert r.stdout.split() == ["1", "1"], r.stderr
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env=dict(env, OPENBLAS_NUM_THREADS="2"))
    assert r.stdout.split()[0] == "2", r.stderr

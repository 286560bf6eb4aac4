"""``python -m bench.run_child FILE [--no-arm]``: time one whole ``ptr run`` in this process.

Prints one JSON line: seconds (wall), cpu_seconds, status, maxrss_kb and the tail of stderr.
The command's imports are done before the clock starts (the ``startup`` group times those).
"""
from __future__ import annotations

import io
import json
import os
import resource
import sys
import time


def main() -> None:
    path, rest = sys.argv[1], sys.argv[2:]
    from pointing.runtime import cli
    import pointing.lang.checker  # noqa: F401  (imported by the command; not timed here)
    import pointing.lang.tools  # noqa: F401  (read_script)
    import pointing.runtime.session  # noqa: F401
    if "--no-arm" not in rest:
        import pointing.runtime.arms.sim  # noqa: F401
    out, err = sys.stdout, sys.stderr
    devnull = open(os.devnull, "w", encoding="utf-8")
    tail = io.StringIO()
    sys.stdout, sys.stderr = devnull, tail
    try:
        c, t = time.process_time(), time.perf_counter()
        status = cli.main(["run", path, *rest])
        t, c = time.perf_counter() - t, time.process_time() - c
    finally:
        sys.stdout, sys.stderr = out, err
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(json.dumps({"seconds": t, "cpu_seconds": c, "status": status, "maxrss_kb": rss,
                      "stderr": tail.getvalue()[-3000:]}))


if __name__ == "__main__":
    main()

"""Per-call CPU timing shared by the per-model benchmarks (bogie_derivatives.py,
track_kernels.py): each times a dict of ``label -> (fn, x, u)`` calls in a worker process."""

from __future__ import annotations

import json
import sys
import time


def cpu_per_call(functions: dict, number: int) -> dict[str, float]:
    """CPU time [us] of one call ``fn(0.1, x, u)`` of each function, from ``number`` calls."""
    out = {}
    for label, (fn, x, u) in functions.items():
        t0 = time.process_time()
        for _ in range(number):
            fn(0.1, x, u)
        out[label] = (time.process_time() - t0) / number * 1e6
    return out


def serve(functions: dict, number: int) -> None:
    """Warm every function once, say "ready", then time them once per line read on stdin,
    each repeat's timings a JSON line on stdout."""
    for fn, x, u in functions.values():
        fn(0.1, x, u)                                   # warm
    print("ready", flush=True)
    for _ in sys.stdin:
        print(json.dumps(cpu_per_call(functions, number)), flush=True)


def medians_by_mode(script: str, worker_args: list[str], functions: dict, base: dict | None,
                    repeat: int, number: int) -> dict[str, dict[str, float]]:
    """Median CPU time [us] per call of ``functions`` compiled (this process), interpreted
    (``script --worker *worker_args`` with RAILCOSIM_NUMBA=0, which :func:`serve`\\s the same
    calls) and of ``base`` (another copy of the package, or None), the modes alternating
    over ``repeat`` rounds of ``number`` calls."""
    import os
    import statistics
    import subprocess

    for fn, x, u in functions.values():
        fn(0.1, x, u)                                   # compile or load the kernels
    sub = subprocess.Popen([sys.executable, script, "--worker", *worker_args],
                           stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                           env={**os.environ, "RAILCOSIM_NUMBA": "0"})
    assert sub.stdout.readline().strip() == "ready"
    times: dict[str, dict[str, list[float]]] = {"compiled": {}, "interpreted": {},
                                                 "baseline": {}}
    for _ in range(repeat):
        for label, value in cpu_per_call(functions, number).items():
            times["compiled"].setdefault(label, []).append(value)
        sub.stdin.write("go\n")
        sub.stdin.flush()
        for label, value in json.loads(sub.stdout.readline()).items():
            times["interpreted"].setdefault(label, []).append(value)
        if base is not None:
            for label, value in cpu_per_call(base, number).items():
                times["baseline"].setdefault(label, []).append(value)
    sub.stdin.close()
    sub.wait()
    return {mode: {k: statistics.median(v) for k, v in t.items()} for mode, t in times.items()}

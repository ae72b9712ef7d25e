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

"""Shell obstacle-course convergence table (markdown), as in docs/shellfe.md.

    python benchmarks/bench_shell_obstacle.py
"""
from __future__ import annotations

import time

from shellfe import obstacle as ob

PLAN = [
    ("scordelis_lo", lambda p, n: ob.scordelis_lo(n, p), [(2, 4), (2, 8), (2, 16), (2, 32), (3, 4), (3, 8), (3, 16)]),
    ("pinched_cylinder", lambda p, n: ob.pinched_cylinder(*n, p),
     [(3, (8, 16)), (3, (16, 32)), (3, (32, 64)), (3, (32, 128)), (3, (48, 128))]),
    ("hemisphere", lambda p, n: ob.hemisphere(*n, p),
     [(2, (8, 32)), (2, (16, 64)), (3, (4, 16)), (3, (8, 32)), (3, (16, 64)), (3, (24, 96))]),
]


def main() -> None:
    print("| benchmark | degree | elements | dofs | value | reference | ratio | time [s] |")
    print("|---|---|---|---|---|---|---|---|")
    for name, fn, cases in PLAN:
        for p, n in cases:
            t = time.perf_counter()
            r = fn(p, n)
            print(f"| {name} | {p} | {r.elements[0]} x {r.elements[1]} | {r.n_dofs} | {r.value:.5g} | "
                  f"{r.reference:.5g} | {r.ratio:.4f} | {time.perf_counter() - t:.1f} |", flush=True)


if __name__ == "__main__":
    main()

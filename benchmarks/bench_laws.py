"""Time per point of law.evaluate(gap, order) for every registered law and variant.

    python benchmarks/bench_laws.py [--sizes 1e3 1e4 1e5 1e6] [--repeat 3] [--no-example]

Prints ns per point for order 0 (energy), 1 (+ traction), 2 (+ tangent) at
each batch size, best of ``--repeat`` interleaved runs (2 at 1e6). The example plugin
``examples/plugin-lj104`` is included (registered in memory) unless
``--no-example``. Gaps: g_n uniform in 0.29-1 nm, tangential in +-10 nm;
per-point fields from the ranges in contactlaws.FIELDS.
"""
from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np

import contactlaws
from contactlaws import FIELDS, Registry
from contactlaws.verification import _variant_combinations

ROOT = Path(__file__).resolve().parents[1]


def build_registry(with_example: bool) -> Registry:
    plugins = []
    if with_example:
        sys.path.insert(0, str(ROOT / "examples" / "plugin-lj104" / "src"))
        import contactlaws_lj104.plugin as lj104

        if "lj104" not in contactlaws.registry().laws:
            plugins.append(("lj104", lj104))
    return Registry(plugins=plugins)


def best_time(fn, repeat: int) -> float:
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=float, nargs="+", default=[1e3, 1e4, 1e5, 1e6])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--no-example", action="store_true", help="leave out examples/plugin-lj104")
    args = ap.parse_args(argv)
    reg = build_registry(not args.no_example)
    rng = np.random.default_rng(0)
    sizes = [int(s) for s in args.sizes]
    print(f"# contactlaws evaluate() benchmark, numpy {np.__version__}, python {platform.python_version()}, "
          f"{platform.machine()}; ns per point, best of {args.repeat}")
    print(f"{'law':<10} {'variants':<18} {'N':>8} {'order 0':>9} {'order 1':>9} {'order 2':>9}  2/0")
    for name in sorted(reg.laws):
        for var in _variant_combinations(sorted(reg.variants)):
            try:
                law = reg.build(name, None, var, below_limit="ignore")
            except TypeError:
                continue            # variant does not apply (e.g. strain on a law without periods)
            for n in sizes:
                g = np.column_stack([rng.uniform(0.29, 1.0, n), rng.uniform(-10, 10, (n, 2))])
                fields = {f: rng.uniform(*FIELDS[f][2], n) for f in law.required_fields}
                law.evaluate(g[:10], 2, **{k: v[:10] for k, v in fields.items()})  # warm up
                rep = args.repeat if n < 10**6 else max(1, min(args.repeat, 2))
                # interleave the orders so that load from other processes hits all three alike
                t = [np.inf] * 3
                for _ in range(rep):
                    for k in (0, 1, 2):
                        t[k] = min(t[k], best_time(lambda k=k: law.evaluate(g, k, **fields), 1) / n * 1e9)
                print(f"{name:<10} {'+'.join(var) or '-':<18} {n:>8} {t[0]:>9.1f} {t[1]:>9.1f} {t[2]:>9.1f}"
                      f"  {t[2] / t[0]:.1f}x", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

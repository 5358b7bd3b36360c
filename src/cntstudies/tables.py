"""Plain-text tables of results for the command line (units in the headers)."""
from __future__ import annotations

from typing import Any


def print_comparison(ds: Any, unit: str) -> None:
    """One row per fidelity of a :func:`cntstudies.ladder.compare` dataset, units in the header."""
    print(f"# {'fidelity':<15} {'amplitude [' + unit + ']':>20} {'error_max [' + unit + ']':>20} {'error_rel':>10} "
          f"{'time [s]':>9} {'memory [MiB]':>13} {'size':>9} status")
    for f in ds.fidelity.values:
        r = ds.sel(fidelity=f)
        print(f"  {f:<15} {float(r.amplitude):20.6e} {float(r.error_max):20.6e} {float(r.error_rel):10.3e} "
              f"{float(r.wall_time):9.3f} {float(r.peak_memory):13.2f} {int(r['size']):9d} {str(r.status.item())[:60]}")

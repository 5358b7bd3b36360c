"""Produce the rigid flat-bilayer scans committed under tests/atomistic/data/.

Run:  python examples/atomistic/make_flat_scans.py [outdir]   (needs the [md] extra; ~3 min serial)
"""
import sys
from pathlib import Path

from contactlaws import archive
from cntatomistic.scans import flat_scan

CASES = {
    "flat_LJ.nc": dict(potential="LJ", lj_style="lj/smooth/linear"),               # 6 sigma, smooth
    "flat_LJ_cut3sigma_shift.nc": dict(potential="LJ", lj_style="lj/cut-shift", cutoff=10.2),
    "flat_LJ_airebo.nc": dict(potential="LJ-AIREBO"),                               # LJ inside AIREBO, 3 sigma
    "flat_KC.nc": dict(potential="KC"),
    "flat_Lebedeva.nc": dict(potential="Lebedeva"),
}

if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "tests/atomistic/data")
    only = sys.argv[2:]
    for fname, kw in CASES.items():
        if only and fname not in only:
            continue
        ds = flat_scan(**kw)
        archive.write(ds, out / fname)
        print(f"{fname}: {ds.attrs['points']} points in {ds.attrs['wall_time_s']:.1f} s")

"""Gather the committed LAMMPS curves of the paper's cases into the package's reference data.

    python scripts/md_reference.py            # writes src/cntstudies/data/md_reference.json

Source: the ladder benchmark's atomistic records (``benchmarks/results/ladder/case*--md_*.json``,
made by ``python benchmarks/bench_ladder.py``): rigid ideal tubes (``md_rigid``) and flexible molecular
statics with REBO walls and AIREBO's LJ between them (``md_statics``), already scaled to the paper's
tube length. The figures overlay these curves where the paper's figures show MD
(``contactlaws figure compare``); the data are ours, not digitized from the paper.
"""
from __future__ import annotations

import json
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCE = ROOT / "benchmarks" / "results" / "ladder"
TARGET = ROOT / "src" / "cntstudies" / "data" / "md_reference.json"
LABELS = {"md_rigid": "LAMMPS rigid tubes", "md_statics": "LAMMPS flexible statics (REBO + AIREBO LJ)"}


def gather() -> dict:
    out: dict = {"source": "benchmarks/results/ladder (python benchmarks/bench_ladder.py)",
                 "description": "LAMMPS curves of the paper's Cases 1-3 at the paper's tube length", "curves": []}
    for path in sorted(SOURCE.glob("case*--md_*.json")):
        m = re.match(r"case(\d)-(pullout|twist)--(md_\w+)\.json", path.name)
        rec = json.loads(path.read_text())
        if not m or rec.get("status") != "ok":
            continue
        out["curves"].append({
            "case": int(m.group(1)), "mode": m.group(2), "model": m.group(3), "label": LABELS[m.group(3)],
            "variable": rec["variable"], "output": rec["output"], "units": rec["units"],
            "values": rec["values"], "curve": rec["curve"], "atoms": rec.get("size"),
            "scale_to_paper_length": rec.get("scale_to_paper_length", 1.0), "changes": rec.get("changes", {}),
            "record": path.name, "created": rec.get("created", "")})
    return out


if __name__ == "__main__":
    data = gather()
    TARGET.write_text(json.dumps(data, indent=1) + "\n")
    print(f"wrote {TARGET.relative_to(ROOT)}: {len(data['curves'])} curves")

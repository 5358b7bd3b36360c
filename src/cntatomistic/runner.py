"""A LAMMPS session on a :class:`~cntatomistic.structures.Structure`.

Sets up ``units metal``, ``atom_style full``, the given pair commands and a
thermo output of the potential energy; gives numpy views of positions and
forces by atom id, and records every command sent (stored in dataset attributes).
"""
from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from .adapter import new_lammps
from .structures import Structure


class LammpsSession:
    """Context manager around a quiet serial LAMMPS instance."""

    def __init__(self, structure: Structure, pair_commands_factory, neighbor_skin: float = 1.0,
                 extra: list[str] | None = None) -> None:
        self.structure = structure
        self._tmp = tempfile.TemporaryDirectory(prefix="contactlaws-lammps-")
        self.dir = Path(self._tmp.name)
        self.lmp = new_lammps()
        self.log: list[str] = []
        data = structure.write_data(self.dir / "structure.data")
        self.cmd("units metal", "atom_style full", f"boundary {structure.boundary()}",
                 "atom_modify map array sort 0 0.0", f"read_data {data}")
        self.cmd(*pair_commands_factory(self.dir))
        self.cmd(f"neighbor {neighbor_skin} bin", "neigh_modify every 1 delay 0 check yes",
                 "thermo_style custom step pe", *(extra or []))
        n = structure.n_atoms
        self.types = structure.types.copy()
        self.n = n

    def cmd(self, *lines: str) -> None:
        for line in lines:
            self.log.append(line.replace(str(self.dir), "<run dir>"))
            self.lmp.command(line)

    def evaluate(self) -> float:
        """``run 0``; returns the potential energy [eV]."""
        self.lmp.command("run 0 post no")
        return float(self.lmp.get_thermo("pe"))

    def _by_id(self, name: str) -> np.ndarray:
        ids = np.asarray(self.lmp.numpy.extract_atom("id"))[: self.n]
        arr = np.asarray(self.lmp.numpy.extract_atom(name))[: self.n]
        out = np.empty_like(arr)
        out[ids - 1] = arr
        return out

    def positions(self) -> np.ndarray:
        """Positions by atom id [Angstrom] (unwrapped only for non-periodic axes)."""
        return self._by_id("x").copy()

    def forces(self) -> np.ndarray:
        """Forces by atom id [eV/Angstrom] from the last run or minimization."""
        return self._by_id("f").copy()

    def close(self) -> None:
        if self.lmp is not None:
            self.lmp.close()
            self.lmp = None
        self._tmp.cleanup()

    def __enter__(self) -> "LammpsSession":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


class Stopwatch:
    def __init__(self) -> None:
        self.t0 = time.perf_counter()

    def __call__(self) -> float:
        return time.perf_counter() - self.t0

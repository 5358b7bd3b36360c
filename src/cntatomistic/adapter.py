"""The one place that loads LAMMPS (the optional ``[md]`` extra).

The PyPI ``lammps`` wheel links against ``libmpi.so.12``, which the ``mpich``
wheel installs into ``<sys.prefix>/lib``; it is found only if it is loaded
globally before ``from lammps import lammps``. :func:`new_lammps` does that,
starts a quiet serial instance (no screen output, no log file) and returns it.
LAMMPS runs in ``metal`` units (Angstrom, eV); conversion to the toolkit's
nm / nN units happens in the callers (:data:`EV_PER_A2_TO_NN_PER_NM`).
"""
from __future__ import annotations

import ctypes
import functools
import os
import sys
from pathlib import Path
from typing import Any

#: 1 eV = 0.1602176634 nN nm
EV_TO_NN_NM = 0.1602176634
#: 1 eV/Angstrom^2 = 16.02176634 nN/nm (energy per area)
EV_PER_A2_TO_NN_PER_NM = EV_TO_NN_NM / 1.0e-2
#: 1 eV/Angstrom = 1.602176634 nN (force)
EV_PER_A_TO_NN = EV_TO_NN_NM / 1.0e-1

INSTALL_HINT = ('install the atomistic extra: pip install -e ".[md]" '
                '(or pip install "lammps==2025.7.22.4.0" mpich)')


class LammpsUnavailable(ImportError):
    """LAMMPS (the ``[md]`` extra) is not installed or cannot be loaded."""


def _load_mpi() -> None:
    lib = os.path.join(sys.prefix, "lib", "libmpi.so.12")
    if os.path.exists(lib):
        ctypes.CDLL(lib, mode=ctypes.RTLD_GLOBAL)


@functools.cache
def _import() -> Any:
    try:
        _load_mpi()
        from lammps import lammps  # noqa: PLC0415
    except (ImportError, OSError) as exc:
        raise LammpsUnavailable(f"LAMMPS is not available ({exc}); {INSTALL_HINT}") from None
    return lammps


def lammps_available() -> tuple[bool, str]:
    """``(True, version)`` if LAMMPS loads, else ``(False, reason with install hint)``."""
    try:
        cls = _import()
        lmp = cls(cmdargs=["-screen", "none", "-log", "none", "-nocite"])
        try:
            missing = [p for p in ("MANYBODY", "INTERLAYER", "MOLECULE") if not lmp.has_package(p)]
            version = str(lmp.version())
        finally:
            lmp.close()
    except Exception as exc:  # LammpsUnavailable or a broken library
        return False, str(exc)
    if missing:
        return False, f"LAMMPS {version} lacks package(s) {missing}; {INSTALL_HINT}"
    return True, version


def new_lammps(log: str | os.PathLike[str] | None = None) -> Any:
    """A serial LAMMPS instance without screen output (log file only if ``log`` is given)."""
    cls = _import()
    args = ["-screen", "none", "-nocite", "-log", str(log) if log is not None else "none"]
    return cls(cmdargs=args)


def lammps_version() -> str:
    lmp = new_lammps()
    try:
        return str(lmp.version())
    finally:
        lmp.close()


def shipped_potentials_dir() -> Path:
    """Directory of the potential files shipped with the PyPI wheel."""
    _import()
    import lammps as pkg  # noqa: PLC0415

    path = Path(pkg.__file__).parent / "share" / "lammps" / "potentials"
    if not path.is_dir():
        raise LammpsUnavailable(f"no potentials directory at {path}; {INSTALL_HINT}")
    return path

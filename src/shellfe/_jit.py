"""Whether numba is there (and wanted): the switch of every compiled kernel module."""
from __future__ import annotations

import os

try:
    if os.environ.get("SHELLFE_COMPILED", "1") == "0":
        raise ImportError("disabled by SHELLFE_COMPILED=0")
    import numba
    HAVE_NUMBA = True
except ImportError:          # pragma: no cover - exercised where numba is absent
    numba = None
    HAVE_NUMBA = False


def enabled() -> bool:
    """Whether the compiled kernels are used."""
    return HAVE_NUMBA

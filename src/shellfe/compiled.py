"""Compiled point kernels (numba), with the NumPy implementations as the reference.

numba compiles plain loops over quadrature points to machine code, so a kernel reads like the
per-point formula and costs about what its arithmetic costs; the NumPy versions do the same work
as stacks of small array operations, whose per-call overhead dominates at the few thousand points
of a coarse wall (see ``docs/performance.md`` for the measured choice against JAX). numba is
optional: without it (or with ``SHELLFE_COMPILED=0``) every caller takes the NumPy path, and the
tests check that both agree to 1e-12.

The kernels live in :mod:`shellfe.compiled_shell` (shell energy, blocks, forces, surface jet, CSR
scatter), :mod:`shellfe.compiled_bspline` (basis derivatives) and :mod:`shellfe.compiled_contact`
(radial projection, gap, contact gradient, Hessian and blocks); this module is their one entry point.
"""
from __future__ import annotations

from ._jit import HAVE_NUMBA, enabled  # noqa: F401
from .compiled_bspline import basis_derivatives  # noqa: F401
from .compiled_contact import (PROJ_FAR_SIDE, PROJ_NO_CONVERGENCE, PROJ_NONFINITE, PROJ_OFF_END,  # noqa: F401
                               PROJ_OK, contact_blocks, contact_gradient, radial_gap, radial_hessian,
                               radial_projection)
from .compiled_shell import kl_blocks, kl_forces, scatter_node_blocks, shell_energy, surface_jet  # noqa: F401

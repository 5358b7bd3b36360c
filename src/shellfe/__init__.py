"""shellfe: nonlinear isogeometric Kirchhoff-Love shell engine with contact.

Small composable pieces: B-spline bases (:mod:`shellfe.bspline`), exact analytic
reference surfaces (:mod:`shellfe.geometry`), the displacement space
(:mod:`shellfe.space`), the KL kernel (:mod:`shellfe.kernel`), materials
(:mod:`shellfe.materials`), assembly (:mod:`shellfe.assemble`), constraints and
Newton-Raphson (:mod:`shellfe.constraints`, :mod:`shellfe.solve`), contact with
a rigid movable cylinder through any contact law object (:mod:`shellfe.contact`),
one wall against a rigid cylinder (:mod:`shellfe.tube`), coaxial deformable walls
(:mod:`shellfe.walls`) and the obstacle course (:mod:`shellfe.obstacle`). The
engine takes explicit geometry, material and law objects; the nanotube scenes
that name them (chiralities, parameter sets, the paper's cases) and the
``shellfe`` command are in :mod:`cntstudies`.
Specification: Mokhalingam, Gupta & Sauer, PRB 109, 035435 (2024), Secs. 5-6;
see docs/shellfe.md.
"""
from .assemble import GravityLoad, ShellModel
from .bspline import BSplineBasis1D
from .constraints import Constraints
from .contact import CylinderContact
from .geometry import Cylinder, Plane, Sphere
from .materials import IsotropicKL, SheetMaterial, available_materials, get_material
from .problem import ShellProblem, body_load, point_load
from .solve import NewtonOptions, PathResult, StepInfo, solve_path
from .space import ShellSpace
from contactlaws._version import package_version as _package_version

__version__ = _package_version()  #: the installed graphene-contact distribution's version

__all__ = ["__version__", "BSplineBasis1D", "Plane", "Cylinder", "Sphere", "ShellSpace", "ShellModel", "GravityLoad",
           "SheetMaterial", "IsotropicKL", "get_material", "available_materials", "Constraints", "ShellProblem",
           "point_load", "body_load", "NewtonOptions", "PathResult", "StepInfo", "solve_path", "CylinderContact"]

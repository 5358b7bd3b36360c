"""cntstudies: the orchestration layer on top of the law package and the engines.

A scene (:mod:`cntstudies.scene`: a tube pair or bilayer, a law, one loading) runs at any fidelity
(:mod:`cntstudies.fidelity`: closed form, rigid quadrature, the shell engine :mod:`shellfe` with one or
all walls deformable, the atomistic reference :mod:`cntatomistic`); :func:`cntstudies.ladder.compare`
and :func:`cntstudies.ladder.auto` put them side by side, :mod:`cntstudies.study` runs sweeps,
:mod:`cntstudies.plots` draws them and :mod:`cntstudies.cli` is the ``contactlaws`` command.

Imports run one way: :mod:`contactlaws` (laws, kinematics, rigid results, archive) at the bottom, the
engines :mod:`shellfe` and :mod:`cntatomistic` above it, this package on top (docs/architecture.md).
"""
from contactlaws._version import package_version as _package_version

__version__ = _package_version()  #: the installed graphene-contact distribution's version

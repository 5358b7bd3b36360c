"""Multi-shell Fourier interlayer law for graphene bilayers (a contactlaws plugin)."""
from .law import MultiShellLaw, MultiShellParameters, ShellTerm, reciprocal_shells

__all__ = ["MultiShellLaw", "MultiShellParameters", "ShellTerm", "reciprocal_shells"]

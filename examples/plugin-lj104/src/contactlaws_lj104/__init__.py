"""Example third-party plugin for contactlaws: the Lennard-Jones 10-4 sheet-sheet law."""
from .law import LJ104Law, LJ104Parameters, carbon_parameters

__all__ = ["LJ104Law", "LJ104Parameters", "carbon_parameters"]
__version__ = "0.1.0"

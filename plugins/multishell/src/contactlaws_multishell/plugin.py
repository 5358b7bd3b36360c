"""Entry point: registers the ``multishell`` law and its parameter sets.

Parameter sets are TOML files in ``parameter_sets/`` (format of
``contactlaws.load_parameter_file``, read by ``contactlaws.package_parameter_sets``); each cites its source.
"""
from contactlaws import LawSpec, hookimpl, package_parameter_sets

from .law import MultiShellLaw, MultiShellParameters


@hookimpl
def contactlaws_laws():
    return [LawSpec(name="multishell", factory=MultiShellLaw, parameter_model=MultiShellParameters,
                    description=MultiShellLaw.description, default_parameter_set="LJ-K1")]


@hookimpl
def contactlaws_parameter_sets():
    return package_parameter_sets("contactlaws_multishell")

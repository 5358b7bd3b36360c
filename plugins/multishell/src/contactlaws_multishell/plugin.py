"""Entry point: registers the ``multishell`` law and its parameter sets.

Parameter sets are TOML files in ``parameter_sets/`` (format of
``contactlaws.load_parameter_file``); each cites its source.
"""
from importlib import resources

from contactlaws import LawSpec, hookimpl, load_parameter_file

from .law import MultiShellLaw, MultiShellParameters


@hookimpl
def contactlaws_laws():
    return [LawSpec(name="multishell", factory=MultiShellLaw, parameter_model=MultiShellParameters,
                    description=MultiShellLaw.description, default_parameter_set="LJ-K1")]


@hookimpl
def contactlaws_parameter_sets():
    folder = resources.files("contactlaws_multishell") / "parameter_sets"
    out = []
    for entry in sorted(folder.iterdir(), key=lambda e: e.name):
        if entry.name.endswith(".toml"):
            with resources.as_file(entry) as path:
                spec = load_parameter_file(path)
            out.append(spec)
    return out

"""The installed distribution's version (one place; importing it costs nothing)."""
from __future__ import annotations


def package_version() -> str:
    """Version of the installed graphene-contact distribution, ``0+unknown`` in an uninstalled source tree."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("graphene-contact")
    except PackageNotFoundError:  # pragma: no cover - a source tree without installation
        return "0+unknown"

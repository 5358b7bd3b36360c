"""Errors of scene descriptions."""
from __future__ import annotations


class SceneError(ValueError):
    """An invalid scene description (the message names the field)."""

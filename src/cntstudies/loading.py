"""One loading description for every scene and engine: what moves, from where to where, in how many steps.

``mode``: ``pullout`` (the inner tube's axial displacement ``u`` [nm]), ``twist`` (its rotation ``phi`` [rad])
or ``slide`` (a bilayer's sliding distance ``s`` [nm]); ``start`` and ``stop`` the first and last value
(default ``stop``: one period of the scene's pair after ``start``), ``steps`` the load steps after the
start, or ``points``: explicit values walked in order; ``relative_rotation`` (pull-out) whether the walls' relative
rotation about the axis is held at 0, left free, or held at the walls' symmetric orientation. The shell engine's
scene files may use the older names ``kind``, ``max``, ``n_steps`` and ``values`` for ``mode``, ``stop``, ``steps`` and ``points``.
"""
from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np
from pydantic import AliasChoices, BaseModel, ConfigDict, Field, field_validator, model_validator

from .errors import SceneError


class Loading(BaseModel):
    """The load path of a scene (see the module docstring); lengths in nm, angles in rad."""

    model_config = ConfigDict(frozen=True, extra="forbid", populate_by_name=True)

    mode: Literal["pullout", "twist", "slide"] = Field(
        "pullout", validation_alias=AliasChoices("mode", "kind"), description="tubes: pullout/twist; bilayer: slide")
    start: float = Field(0.0, allow_inf_nan=False, description="first u [nm] or phi [rad]")
    stop: float | None = Field(None, allow_inf_nan=False, validation_alias=AliasChoices("stop", "max"),
                               description="last u [nm] or phi [rad]; default start + one period")
    steps: int = Field(24, ge=1, le=100000, validation_alias=AliasChoices("steps", "n_steps"),
                       description="load steps after the start")
    points: tuple[float, ...] | None = Field(None, validation_alias=AliasChoices("points", "values"),
                                             description="explicit load values (u [nm] or phi [rad]) walked in "
                                             "order from the relaxed state, instead of stop / steps")
    relative_rotation: Literal["held", "free", "symmetric"] = Field(
        "held", description="pull-out: the walls' relative rotation about the axis held at 0 (the paper's FE, "
        "Sec. CNT pull-out), free, left to the interaction (statics that prescribe only the walls' axial "
        "separation; armchair walls then turn by up to 1e-2 rad), or symmetric: held at the orientation of least "
        "energy among those where a mirror plane of both walls makes the registry's moment vanish "
        "(cntstudies.orientation; where free statics settle)")

    @field_validator("points")
    @classmethod
    def _points(cls, v):
        if v is not None and (len(v) == 0 or not all(math.isfinite(x) for x in v)):
            raise ValueError(f"loading.values needs at least one finite load value (got {v})")
        return v

    @model_validator(mode="after")
    def _rotation(self) -> "Loading":
        if self.relative_rotation != "held" and self.mode != "pullout":
            raise ValueError(f"loading.relative_rotation = {self.relative_rotation!r} is for pull-out (mode = "
                             f"{self.mode!r}: twisting prescribes the rotation, sliding has none)")
        return self

    # -- the names of the shell engine's scene files ----------------------------------------
    @property
    def kind(self) -> str:
        return self.mode

    @property
    def max(self) -> float | None:
        return self.stop

    @property
    def n_steps(self) -> int:
        return self.steps

    # -- what the path means --------------------------------------------------------------------
    @property
    def variable(self) -> str:
        """The load variable's name: ``u`` [nm], ``phi`` [rad] or ``s`` [nm]."""
        return {"pullout": "u", "twist": "phi", "slide": "s"}[self.mode]

    @property
    def output(self) -> str:
        """The output curve's name: ``pullout_force`` [nN], ``twisting_moment`` [nN nm], ``sliding_traction``."""
        return {"pullout": "pullout_force", "twist": "twisting_moment", "slide": "sliding_traction"}[self.mode]

    def values(self, pair: Any | None, period: float | None = None) -> np.ndarray:
        """The scene's path: ``steps + 1`` values from ``start`` to ``stop`` (default one axial period (pull-out),
        torque period (twist) of ``pair``, or two lattice periods ``period`` (slide) after ``start``)."""
        if self.points is not None:
            return np.asarray(self.points, float)
        if self.stop is not None:
            stop = self.stop
        elif self.mode == "pullout":
            stop = self.start + (pair.axial_period or 1.0)
        elif self.mode == "twist":
            stop = self.start + pair.torque_period
        else:
            stop = self.start + 2.0 * (period or 1.0)
        if stop == self.start:
            raise SceneError("loading.stop equals loading.start: the path is empty")
        return np.linspace(self.start, stop, self.steps + 1)

    def path(self, default_max: float) -> np.ndarray:
        """The shell engines' path from the relaxed state: ``points`` if given, else ``steps + 1`` uniform values
        from 0 to ``stop`` (default ``default_max``)."""
        if self.points is not None:
            return np.asarray(self.points, float)
        smax = self.stop if self.stop is not None else default_max
        return smax * np.arange(self.steps + 1) / self.steps


def check_tube_path(loading: Loading) -> None:
    """The shell engines walk pull-out or twisting from the relaxed state at 0: refuse a sliding path or a path
    that starts elsewhere (ValueError naming the field)."""
    if loading.mode not in ("pullout", "twist"):
        raise ValueError(f"loading.mode = {loading.mode!r} is for bilayer scenes; a tube scene takes 'pullout' or "
                         "'twist'")
    if loading.start != 0.0:
        raise ValueError(f"loading.start = {loading.start} : the shell engines start at the relaxed state u = 0 "
                         "(give the path with loading.stop or loading.values)")

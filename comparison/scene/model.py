"""What a scene is: a design, its cases and the settings of each model (immutable)."""

from __future__ import annotations

from dataclasses import dataclass, field

from bar_hinge.design import KreslingDesign
from bar_hinge.kresling import KreslingStiffness

__all__ = ["BarHingeSettings", "Case", "Scene", "SceneError", "ShellFESettings"]


class SceneError(ValueError):
    """An invalid scene file; the message names the file, the key and its line."""


@dataclass(frozen=True)
class Case:
    """One test of a scene: ``test`` in {"bend", "snap"} on modules in ``states``."""

    test: str
    states: tuple[int, ...]

    @property
    def label(self) -> str:
        return f"{self.test}-{''.join(map(str, self.states))}"


@dataclass(frozen=True)
class BarHingeSettings:
    """Settings of the bar-hinge runs (see :func:`bar_hinge.bend.three_point_bend`), SI.

    Attributes
    ----------
    steps : int
        Displacement steps of a bend.
    support, axial : str
        Supports of the bend (``"axis"``/``"ring"``, ``"free"``/``"fixed"``).
    y_max : float
        Largest deflection of a bend [m] (``y_max_mm`` in the scene file).
    snap_steps : int
        Target path steps of a snap-through.
    stiffness : KreslingStiffness
    """

    steps: int = 4
    support: str = "axis"
    axial: str = "free"
    y_max: float = 5e-3
    snap_steps: int = 40
    stiffness: KreslingStiffness = field(default_factory=KreslingStiffness)


@dataclass(frozen=True)
class ShellFESettings:
    """Settings of the shell FE runs (passed to :func:`shell_fe.kresling.bend.kresling_bend_fe`),
    SI.

    Attributes
    ----------
    h : float
        Global mesh size [m] (``h_mm`` in the scene file).
    strip_width : float
        Crease strip width [m] (``strip_width_mm`` in the scene file).
    extra : dict
        Further keyword arguments (``facet_bending_factor``, ``min_elements_across``,
        ``membrane``, ``sections``: ``"bar"`` or ``"specimen"``).
    """

    h: float = 2e-3
    strip_width: float = 1e-3
    extra: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Scene:
    """One scene file, validated: a design, its cases, the models to run (``None``: not
    run), the paper's measurements and the outputs to write."""

    name: str
    design: KreslingDesign
    cases: tuple[Case, ...]
    bar_hinge: BarHingeSettings | None = None
    shell_fe: ShellFESettings | None = None
    experiment: dict = field(default_factory=dict)
    outputs: dict = field(default_factory=lambda: {"json": True, "csv": True, "vtk": False})
    description: str = ""
    source: str = ""

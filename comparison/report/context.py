"""What a section of the report gets (:class:`Context`) and gives (:class:`Section`)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from .._cache import ResultCache
from .config import ReportConfig

__all__ = ["Context", "Section"]


@dataclass
class Section:
    """One section of the page.

    Attributes
    ----------
    key : str
        Anchor on the page and key in ``results.json["sections"]``.
    title : str
        Heading (HTML).
    html : list of str
        The body, in order.
    data : dict
        Its numbers for ``results.json`` (units in the keys).
    tables : dict
        CSV name (without ``.csv``) -> rows.
    first : bool
        Shown at the top of the page, before the sections computed earlier (a summary).
    failures : list of dict
        The items of the section that failed, ``{"item": label, "reason": one line}``
        (the section is shown without them; the report lists them at the top).
    """

    key: str
    title: str
    html: list[str] = field(default_factory=list)
    data: dict = field(default_factory=dict)
    tables: dict[str, list[dict]] = field(default_factory=dict)
    first: bool = False
    failures: list[dict] = field(default_factory=list)


@dataclass(frozen=True)
class Context:
    """Everything a section's ``build(ctx)`` may use.

    Attributes
    ----------
    cfg : ReportConfig
        Resolved (``fe`` is a bool).
    cache : ResultCache
        Every computed item goes through it.
    step : callable
        ``step(label)`` after each item: progress and the interruption checkpoint.
    out : Path
        The (temporary) output directory; figures go to ``figures``, meshes to ``vtk``.
    cache_dir : Path or None
        The cache directory (``None``: no cache), for studies that keep their own files.
    sections : dict
        key -> :class:`Section` of the sections built so far.
    models : dict
        ``results.json["models"]``: the raw model results, filled by the sections.
    """

    cfg: ReportConfig
    cache: ResultCache
    step: Callable[[str], None]
    out: Path
    cache_dir: Path | None
    sections: dict[str, Section] = field(default_factory=dict)
    models: dict = field(default_factory=dict)

    @property
    def fig_dir(self) -> Path:
        """Where the figures are written (``out/figures``)."""
        return self.out / "figures"

    @property
    def fe_levels(self) -> list[dict] | None:
        """The FE mesh levels of the Table, ``None`` without FE."""
        return self.cfg.fe_mesh_levels() if self.cfg.fe else None

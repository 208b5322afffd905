"""What the report computes: :class:`ReportConfig`."""

from __future__ import annotations

from dataclasses import dataclass, replace

__all__ = ["EXTENDED_STUDIES", "ReportConfig"]

#: The extended studies, left out unless asked for (``kresling report --with``): each
#: adds many FE runs to the full report (measured times in ``docs/report.md``).
#: ``specimen``: the specimen Table with bands, the calibration and the gap ledger
#: (about 160 linear FE bends); ``fe-snap``: the FE snap-through paths (two designs).
EXTENDED_STUDIES = ("specimen", "fe-snap")


@dataclass(frozen=True)
class ReportConfig:
    """What the report computes.

    Attributes
    ----------
    quick : bool
        Coarse settings (tests; under a minute).
    fe : bool or None
        Run the shell FE reference; ``None``: when it is installed.
    fe_levels : {"full", "quick", "coarse"}
        The FE mesh sequence of the Table (:meth:`fe_mesh_levels`).
    fe_strip_width_mm : float
        Crease strip width of the FE [mm].
    sweep, arm, pictures : bool
        Write these sections.
    extended : tuple of str
        The extended studies to run (a subset of :data:`EXTENDED_STUDIES`; full report
        with the FE only).
    """

    quick: bool = False
    fe: bool | None = None
    fe_levels: str = "full"
    fe_strip_width_mm: float = 1.0
    sweep: bool = True
    arm: bool = True
    pictures: bool = True
    extended: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        unknown = sorted(set(self.extended) - set(EXTENDED_STUDIES))
        if unknown:
            raise ValueError(
                f"extended studies {', '.join(unknown)} unknown; choose from "
                f"{', '.join(EXTENDED_STUDIES)}"
            )

    def runs(self, study: str) -> bool:
        """Whether the extended ``study`` runs: asked for, the FE on, not ``quick``."""
        return study in self.extended and bool(self.fe) and not self.quick

    def resolved(self) -> ReportConfig:
        """``fe`` decided (installed or not); ``quick`` implies the coarse FE mesh."""
        from shell_fe.availability import fe_available

        cfg = self
        if cfg.fe is None:
            cfg = replace(cfg, fe=fe_available())
        if cfg.quick:
            cfg = replace(cfg, fe_levels="coarse")
        return cfg

    def fe_mesh_levels(self) -> list[dict]:
        """The FE meshes of the Table: keyword arguments of ``kresling_bend_fe`` (SI).

        ``"full"`` and ``"quick"`` are the three-mesh sequences of
        :data:`shell_fe.kresling.bend.MESH_LEVELS`; ``"coarse"`` is the first mesh of
        ``"quick"`` alone (no extrapolation: the quick report shows trends only).
        """
        from shell_fe.kresling.bend import MESH_LEVELS, mesh_level_kwargs

        name = "quick" if self.fe_levels == "coarse" else self.fe_levels
        levels = [mesh_level_kwargs(level) for level in MESH_LEVELS[name]]
        return levels[:1] if self.fe_levels == "coarse" else levels

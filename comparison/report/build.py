"""The build of the report: the output lock, the cache, the atomic output directory,
progress, section timings, failed items, ``results.json``, the CSV tables and
``index.html``.

A section whose build raises an ordinary error (:func:`comparison._failures.is_item_failure`)
is shown as failed, with the reason, and the other sections are built; a section that
needs a failed one fails with that reason.  Items inside a section may fail alone too (the
Table's nonlinear FE bends, :attr:`comparison.report.context.Section.failures`).  Every
failed item is listed at the top of the page and in ``results.json["meta"]["failed"]``;
the items that finished are in the cache, so a rerun computes only what failed.
"""

from __future__ import annotations

import html
import platform
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, Protocol

from .. import _jit_locks
from .._cache import ResultCache
from .._failures import is_item_failure, reason
from .._flock import output_lock
from .._io import REPORT_STAMP, atomic_directory, check_replaceable_dir, no_petsc_signal_handlers
from .._signals import checkpoint
from ..payloads import dumps_strict
from . import sections as registry
from .config import ReportConfig
from .context import Context, Section
from .page import page_html, write_csv

__all__ = ["build_report", "build_sections", "failed_items"]


class SectionModule(Protocol):
    """What the build uses of a section (a module of :mod:`.sections`)."""

    KEY: str

    def n_steps(self, cfg: ReportConfig) -> int: ...

    def build(self, ctx: Context) -> Section | None: ...


#: A callable making the progress of a build from ``(total, enabled)``, like :class:`Progress`.
ProgressFactory = Callable[[int, bool], Any]

UNITS = "lengths mm, K_B N m/rad, forces N, times s (keys say so)"


class Progress:
    """A progress bar on stderr (``enabled``) whose every step is an interruption
    checkpoint (:func:`comparison._signals.checkpoint`)."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.bar = None
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(
                total=total, desc="report", unit="item", file=sys.stderr, dynamic_ncols=True
            )

    def step(self, label: str) -> None:
        checkpoint()
        if self.bar is not None:
            self.bar.set_postfix_str(label[:40])
            self.bar.update(1)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _cache_dir(
    out_dir: Path, cfg: ReportConfig, cache_dir: str | Path | bool | None
) -> Path | None:
    """``True``: ``<out_dir>/../.<name>-cache/{quick,full}``; ``None``/``False``: none."""
    if cache_dir is True:
        return out_dir.parent / f".{out_dir.name}-cache" / ("quick" if cfg.quick else "full")
    return Path(cache_dir) if cache_dir else None


def _failure_reason(exc: Exception, failed: set[str]) -> str:
    """The reason of a failed section: a missing earlier section that failed, or ``exc``."""
    missing = exc.args[0] if isinstance(exc, KeyError) and exc.args else None
    if isinstance(missing, str) and missing in failed:
        return f"needs the section {missing!r}, which failed"
    return reason(exc)


def failed_section(module: SectionModule, why: str) -> Section:
    """The section of ``module`` whose build failed: its title, the reason, no results."""
    text = html.escape(why)
    return Section(
        module.KEY,
        getattr(module, "TITLE", module.KEY),
        html=[
            f"<div class='failed'><p>Not computed: {text}</p><p>The items it finished "
            "are cached: the next run computes only what failed.</p></div>"
        ],
        data={"failed": why},
        failures=[{"item": "the section", "reason": why}],
    )


def _build_one(ctx: Context, module: SectionModule, failed: set[str]) -> Section | None:
    try:
        return module.build(ctx)
    except Exception as exc:
        if not is_item_failure(exc):
            raise
        failed.add(module.KEY)
        return failed_section(module, _failure_reason(exc, failed))


def build_sections(
    ctx: Context, sections: Sequence[SectionModule] | None = None
) -> tuple[list[Section], dict[str, float]]:
    """Build every section in order; returns the sections in page order (a section marked
    ``first`` goes to the top) and the build time of each [s].

    A section whose build fails with an ordinary error is replaced by
    :func:`failed_section` (not put into ``ctx.sections``, so that a section needing it
    fails with that reason); an interruption or a full disk ends the build.

    Parameters
    ----------
    ctx : Context
    sections : sequence of section modules, optional
        Default the registry :data:`comparison.report.sections.SECTIONS`.
    """
    page: list[Section] = []
    timings: dict[str, float] = {}
    failed: set[str] = set()
    for module in registry.SECTIONS if sections is None else sections:
        t = time.perf_counter()
        sec = _build_one(ctx, module, failed)
        timings[module.KEY] = time.perf_counter() - t
        if sec is None:
            continue
        if module.KEY not in failed:
            ctx.sections[sec.key] = sec
        if sec.first:
            page.insert(0, sec)
        else:
            page.append(sec)
    return page, timings


def failed_items(sections: Sequence[Section]) -> list[dict]:
    """Every failed item of ``sections``: ``{"section", "title", "item", "reason"}``."""
    return [{"section": s.key, "title": s.title, **f} for s in sections for f in s.failures]


def failures_section(failed: Sequence[dict]) -> Section:
    """The list of the failed items, shown at the top of the page."""
    items = "".join(
        f"<li><a href='#{f['section']}'>{f['title']}</a>: {html.escape(f['item'])}: "
        f"{html.escape(f['reason'])}</li>"
        for f in failed
    )
    return Section(
        "failed",
        "Failed items",
        html=[
            f"<div class='failed'><p>{len(failed)} item(s) of this report failed; the "
            f"rest is complete. A rerun computes only what failed.</p><ul>{items}</ul></div>"
        ],
        first=True,
    )


def write_outputs(out: Path, doc: dict, sections: list[Section], html: str) -> None:
    """``results.json`` (strict JSON), one CSV per non-empty table, ``index.html``."""
    from meshes.files import errors_naming

    with errors_naming(out / "results.json"):  # a full disk names the file
        (out / "results.json").write_text(dumps_strict(doc, indent=1))
    for s in sections:
        for name, rows in s.tables.items():
            if rows:
                write_csv(out / f"{name}.csv", rows)
    with errors_naming(out / "index.html"):
        (out / "index.html").write_text(html)


def build_report(
    out_dir: str | Path,
    config: ReportConfig | None = None,
    *,
    progress: bool = True,
    cache_dir: str | Path | bool | None = True,
    log: Callable[[str], None] | None = None,
    sections: Sequence[SectionModule] = registry.SECTIONS,
    progress_factory: ProgressFactory = Progress,
) -> dict:
    """Compute and write the report; returns the ``results.json`` content.

    Parameters
    ----------
    out_dir : path
        Written at once (:func:`comparison._io.atomic_directory`, stamp
        ``.kresling-report``); a directory the report did not write is refused before
        any work starts, and so is one that another report is writing (the lock
        ``.NAME.lock`` beside it, :func:`comparison._flock.output_lock`).
    config : ReportConfig, optional
    progress : bool
        Show a progress bar on stderr.
    cache_dir : path, True, None or False
        Where every computed item is cached as it finishes (``True``:
        ``<out_dir>/../.<name>-cache/{quick,full}``; ``None``/``False``: no cache).
    log : callable, optional
        Unused; kept for the callers' signature.
    sections : sequence of section modules
        The sections to build, in order (default the registry
        :data:`comparison.report.sections.SECTIONS`); each has ``KEY``,
        ``n_steps(cfg)`` and ``build(ctx)``.
    progress_factory : callable
        Makes the progress from ``(total, enabled)`` (default :class:`Progress`); its
        ``step(label)`` is called once per computed item, ``close()`` at the end.

    Returns
    -------
    dict
        ``results.json``; ``meta["failed"]`` lists the failed items
        (:func:`failed_items`), empty when every item was computed.

    Raises
    ------
    ValueError
        If ``out_dir`` is refused or another report is writing it (before any work).
    """
    no_petsc_signal_handlers()
    _jit_locks.watch()
    check_replaceable_dir(out_dir, "--out", REPORT_STAMP)  # before any work
    with output_lock(out_dir, "--out"):
        return _build(
            Path(out_dir).resolve(), config, progress, cache_dir, sections, progress_factory
        )


def _build(
    out_dir: Path,
    config: ReportConfig | None,
    progress: bool,
    cache_dir: str | Path | bool | None,
    sections: Sequence[SectionModule],
    progress_factory: ProgressFactory,
) -> dict:
    """:func:`build_report` once ``out_dir`` (resolved) is checked and locked."""
    cfg = (config or ReportConfig()).resolved()
    cache_path = _cache_dir(out_dir, cfg, cache_dir)
    cache = ResultCache(cache_path)
    t0 = time.perf_counter()
    prog = progress_factory(sum(m.n_steps(cfg) for m in sections), progress)
    try:
        with atomic_directory(out_dir) as tmp:
            (tmp / "vtk").mkdir(parents=True)
            ctx = Context(cfg=cfg, cache=cache, step=prog.step, out=tmp, cache_dir=cache_path)
            built, timings = build_sections(ctx, sections)
            failed = failed_items(built)
            runtime = time.perf_counter() - t0
            meta = {
                "runtime_s": runtime,
                "quick": cfg.quick,
                "shell_fe": bool(cfg.fe),
                "fe_mesh_levels": cfg.fe_mesh_levels() if cfg.fe else None,
                "fe_strip_width_mm": cfg.fe_strip_width_mm,
                "python": platform.python_version(),
                "cache_hits": cache.hits,
                "cache_misses": cache.misses,
                "cache_recomputed": cache.recomputed,
                "section_times_s": timings,
                "failed": failed,
                "units": UNITS,
            }
            doc = {"meta": meta, "sections": {s.key: s.data for s in built}, "models": ctx.models}
            shown = [failures_section(failed), *built] if failed else built
            write_outputs(tmp, doc, built, page_html(shown, runtime, cfg.quick, bool(cfg.fe)))
    finally:
        prog.close()
    return doc

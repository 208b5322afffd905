"""Report section 9 (the snap-through, FE beside bar-hinge): in every full report with the
FE (the stored whole FE paths, or with ``--with fe-snap`` the whole paths computed);
left out of the quick report and without the FE."""

from __future__ import annotations

from types import SimpleNamespace

from comparison.report.config import ReportConfig
from comparison.report.sections import SECTIONS, snap


def test_snap_section_registered_and_left_out_of_quick():
    assert snap in SECTIONS
    for cfg in (
        ReportConfig(quick=True, fe=False, sweep=False, arm=True, pictures=False),
        ReportConfig(quick=True, fe=True, sweep=False, arm=True, pictures=False),
        ReportConfig(quick=False, fe=False, sweep=False, arm=True, pictures=False),
        ReportConfig(quick=True, fe=True, extended=("fe-snap",)),
        ReportConfig(quick=False, fe=False, extended=("fe-snap",)),
    ):
        assert snap.n_steps(cfg) == 0
        assert snap.build(SimpleNamespace(cfg=cfg)) is None
    # the full report with the FE: the bar-hinge paths and one FE run per design and mesh
    for extended in ((), ("specimen",), ("fe-snap",)):
        full = ReportConfig(quick=False, fe=True, extended=extended)
        assert snap.n_steps(full) == 1 + len(snap.DESIGNS) * len(snap.FE_MESHES)


def test_specimen_section_only_with_its_study():
    from comparison.report.sections import specimen

    assert specimen.n_steps(ReportConfig(quick=False, fe=True)) == 0
    assert specimen.n_steps(ReportConfig(quick=False, fe=True, extended=("fe-snap",))) == 0
    assert specimen.n_steps(ReportConfig(quick=False, fe=True, extended=("specimen",))) > 100


def test_unknown_extended_study_is_refused():
    import pytest

    with pytest.raises(ValueError, match="choose from specimen, fe-snap"):
        ReportConfig(extended=("ledger",))


def test_report_with_refusals_are_one_line_exit_2(tmp_path, capsys):
    from comparison.cli import main

    out = str(tmp_path / "r")
    for argv, text in (
        (["--with", "ledger"], "--with ledger: unknown; choose from specimen,fe-snap"),
        (["--with", "specimen", "--quick"], "--with needs the full report with the FE"),
        (["--with", "fe-snap", "--no-fe"], "--with needs the full report with the FE"),
    ):
        assert main(["report", "--out", out, *argv]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1
        assert text in err[0]
    assert not (tmp_path / "r").exists()

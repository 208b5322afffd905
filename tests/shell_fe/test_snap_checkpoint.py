"""Checkpoints of the FE snap (:mod:`shell_fe.continuation.checkpoint`): the state tables over the
input cells are the same on one rank and on two, put a state back exactly, refuse a table
that does not fit the mesh; a checkpoint written serially resumes on two ranks and one
written on two ranks resumes serially."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from ._mpi import load_case, run_two_ranks


def test_cell_tables_round_trip_and_refuse_a_table_of_another_layout():
    out = load_case("_parallel_case_checkpoint").tables()
    assert out["round_trip"] == 0.0
    swapped, shape = out["errors"]
    assert swapped is not None
    assert "does not fit this mesh's dofs" in swapped
    assert shape is not None
    assert "(72, 27) was expected" in shape


@pytest.mark.slow
def test_cell_tables_are_the_same_on_two_ranks():
    serial = np.array(load_case("_parallel_case_checkpoint").tables()["table"])
    par = run_two_ranks("_parallel_case_checkpoint", timeout=300, args=("tables",))
    assert par["round_trip"] == 0.0
    assert all(e is not None for e in par["errors"])
    np.testing.assert_allclose(np.array(par["table"]), serial, rtol=0, atol=1e-14)


@pytest.mark.slow
def test_checkpoint_resumes_across_rank_counts(tmp_path):
    """Serial run stopped after 1 arc-length step; its checkpoint resumed to 2 steps
    serially and on two ranks (the same states to 1e-8, as the two-rank snap test); the
    checkpoint the two ranks wrote resumed serially to 3 steps (its states kept, the
    resumed force checked against the file's)."""
    from dataclasses import replace

    from bar_hinge.design import KreslingDesign
    from shell_fe.kresling.snap import default_arc_options, kresling_snap_fe

    case = load_case("_parallel_case_checkpoint")
    d = KreslingDesign.from_mm(8, 30.0, 30.0, 0.8)
    arc = default_arc_options()
    ck = tmp_path / "one.npz"
    part = kresling_snap_fe(
        d, **case.SNAP, arc=replace(arc, max_steps=1), checkpoint=ck, allow_partial=True
    )
    shutil.copy(ck, tmp_path / "two.npz")
    serial = case.resume(str(ck), 2)
    par = run_two_ranks(
        "_parallel_case_checkpoint", timeout=600, args=("resume", str(tmp_path / "two.npz"), "2")
    )
    n = len(part.u)
    assert len(serial["u"]) == len(par["u"]) > n
    np.testing.assert_array_equal(par["u"][:n], part.u)  # the stored states, unchanged
    np.testing.assert_allclose(par["u"], serial["u"], rtol=0, atol=1e-8 * max(serial["u"]))
    np.testing.assert_allclose(par["F"], serial["F"], rtol=0, atol=1e-8 * max(serial["F"]))
    assert par["negative_pivots"] == serial["negative_pivots"]
    back = case.resume(str(tmp_path / "two.npz"), 3)
    m = len(par["u"])
    assert len(back["u"]) > m
    np.testing.assert_array_equal(back["u"][:m], par["u"])

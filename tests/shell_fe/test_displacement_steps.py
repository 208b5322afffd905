"""The step control of the FE snap's continuation past a loss of stability
(``_DisplacementSteps`` of :mod:`shell_fe.kresling.snap`), on a model of a fold.

The continuation's energy descent is replaced by a model with a known fold of the followed
branch at ``FOLD``: below it a stable state is near the predictor (the descent converges
in 3 iterations), at and beyond it there is none nearby and the descent falls to a
distant stable state in 50 iterations (converged only if allowed that many).  So the rule
itself is tested: growth, a refused step followed by the smallest one, the jump made by
the smallest step's own descent, and the fold located within one smallest step.  (The
state: ``[shortening, branch]``, branch 1 after the jump, where states are near again.)  The FE
runs of the rule are the slow whole-path tests and ``docs/shell_fe_snap.md``."""

from __future__ import annotations

import itertools
from types import SimpleNamespace

import numpy as np
import pytest

from shell_fe.continuation import branch_switching
from shell_fe.kresling.snap import JUMP_ITERATIONS, STEP_ITERATIONS, _DisplacementSteps

FOLD = 0.537
FALL_ITERATIONS = 50
DU_MIN, DU_MAX = 0.01, 0.2


class _State:
    def __init__(self) -> None:
        self.x = SimpleNamespace(array=np.zeros(3), scatter_forward=lambda: None)


class _Problem:
    """What ``_DisplacementSteps`` uses of a ``NonlinearShell``: the state and the
    tangent predictor (here: the prescribed value written into the state)."""

    def __init__(self) -> None:
        self.w = _State()
        self.calls = []

    def tangent(self):
        return None

    def _factor(self, A):
        return None, 0

    def _tangent_predictor(self, lam, lam_to):
        self.calls.append(lam)
        self.w.x.array[0] = lam_to


def _model_descent(calls):
    def descend(problem, lam, mode, amplitude, *, max_iterations=1000, mu_start=1e-3,
                verbose=False):  # fmt: skip
        calls.append((lam, max_iterations))
        start = problem.w.x.array.copy()
        far = start[1] == 1.0  # on the far branch (after the jump): stable states near
        needed = 3 if lam < FOLD or far else FALL_ITERATIONS
        converged = max_iterations >= needed
        problem.w.x.array[:] = (lam, 1.0 if far or needed > 3 else 0.0, 0.0)
        if not converged:
            problem.w.x.array[:] = start
        return branch_switching.DescentResult(
            converged=converged,
            negative_pivots=0 if converged else -1,
            iterations=min(needed, max_iterations),
            energy_start=1.0,
            energy_end=0.5 if needed == FALL_ITERATIONS else 1.0,
            sign=1.0,
            amplitude=0.0,
            eigenvalue=float("nan"),
            chord_iterations=0,
        )

    return descend


@pytest.fixture
def model(monkeypatch):
    calls = []
    monkeypatch.setattr(branch_switching, "descend_to_stable", _model_descent(calls))
    return calls


def _steps():
    return _DisplacementSteps(
        _Problem(), 0.0, None, u_first=1.0, u_max=1.0, du_max=DU_MAX, du_min=DU_MIN, du=0.05
    )


def test_refused_step_then_the_smallest_then_the_jump_at_the_fold(model):
    steps = _steps()
    log = []
    while steps.lam < 1.0 - 1e-12 and len(log) < 100:
        lam, du = steps.lam, steps.du
        out = steps.step(allow_jump=True)
        log.append((lam, du, out))
    assert steps.lam == pytest.approx(1.0)
    kinds = [(o["kind"], o["jump"]) for _, _, o in log]
    assert kinds.count(("state", True)) == 1  # one fold, one jump
    k = kinds.index(("state", True))
    lam_before, du, out = log[k]
    # the jump: a smallest step from the last stable state before the fold, its own
    # descent (not restarted) going on to the far state
    assert du == pytest.approx(DU_MIN)
    assert FOLD - DU_MIN <= lam_before < FOLD <= lam_before + DU_MIN
    assert out["descent"].iterations == FALL_ITERATIONS > STEP_ITERATIONS
    assert out["lam_to"] == pytest.approx(lam_before + DU_MIN)
    assert model[k] == (pytest.approx(lam_before + DU_MIN), JUMP_ITERATIONS)
    # every refusal was of a longer step, and the next step was the smallest one
    refused = [i for i, (kind, _) in enumerate(kinds) if kind == "refused"]
    assert refused
    for i in refused:
        assert log[i][1] > DU_MIN * (1 + 1e-9)
        assert log[i][2]["iterations"] == STEP_ITERATIONS
        assert log[i + 1][1] == pytest.approx(DU_MIN)
    # growth: 1.5 x after a quick step, up to du_max
    for (_, du0, o), (_, du1, _) in itertools.pairwise(log):
        if o["kind"] == "state" and not o["jump"]:
            assert du1 == pytest.approx(min(DU_MAX, 1.5 * du0))
    # the next step starts from the tangent predictor (no secant increment across the
    # jump): the first step and that one are the only ones that call it
    assert steps.problem.calls == [0.0, pytest.approx(out["lam_to"])]
    assert log[k + 1][2]["kind"] == "state"
    assert not log[k + 1][2]["jump"]


def test_without_a_jump_allowed_the_smallest_step_is_refused(model):
    steps = _steps()
    while steps.lam + steps.du < FOLD:
        steps.step()
    # a step over the fold is refused, then the smallest one too: the caller's jump
    out = steps.step()
    assert out["kind"] == "refused"
    assert not out["jump"]
    assert steps.at_smallest
    for _ in range(100):
        at_min = steps.at_smallest
        out = steps.step(allow_jump=False)
        if out["kind"] == "refused" and at_min:
            break
        assert out["kind"] == "refused" or not out["jump"]  # no jump unless allowed
    assert out["jump"]
    assert out["iterations"] == STEP_ITERATIONS
    assert FOLD - DU_MIN <= steps.lam < FOLD  # the state before the fold is kept
    assert steps.problem.w.x.array[0] == steps.lam
    assert model[-1][1] == STEP_ITERATIONS

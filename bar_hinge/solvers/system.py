"""Assembly and linear solves on the free DOFs of one structure under its supports.

Below ``DENSE_LIMIT`` free DOFs the tangent is assembled straight into its dense free-free and
free-prescribed blocks (scatter indices built once per structure and boundary conditions) and
solved with the dense LAPACK in use (:mod:`bar_hinge.solvers.lapack`); above it the tangent
is assembled sparse and solved with SuperLU.  A singular free-free block raises
:class:`~bar_hinge.solvers.errors.ConvergenceError`.  With the compiled element kernel the
corrector of a displacement-controlled Newton step runs as one compiled call
(:meth:`_System.newton_iterations`).
"""

from __future__ import annotations

import numpy as np

from ..structure import BarHingeStructure, _compiled_module, kernel_in_use
from .errors import ConvergenceError
from .lapack import _BACKEND, _cholesky_factor, _scipy_factor

DENSE_LIMIT = 1500

#: Outcomes of the compiled corrector, as ``bar_hinge._compiled`` numbers them (not imported
#: from there: that would import numba; a test checks that they agree).
_CONVERGED, _DIVERGED, _NOT_FINITE, _NOT_POSITIVE_DEFINITE, _SINGULAR = 0, 1, 2, 3, 4


class _System:
    """Assembly and linear solves on the free DOFs of one structure under its supports.

    ``assemble(u)`` returns the internal force [N] and a tangent: ``(K_ff, K_fp)`` dense
    blocks below ``DENSE_LIMIT`` free DOFs (straight from the element arrays when the
    structure uses :meth:`BarHingeStructure.force_and_stiffness` as it is, else cut from
    its dense matrix), a CSR matrix above.
    """

    def __init__(
        self,
        structure: BarHingeStructure,
        free: np.ndarray,
        pres: np.ndarray,
        records_stability: bool = False,
    ) -> None:
        self.structure = structure
        self.free = free
        self.pres = pres
        self.dense = len(free) <= DENSE_LIMIT
        own = type(structure).force_and_stiffness is BarHingeStructure.force_and_stiffness
        self.blocks = structure._blocks(free, pres) if self.dense and own else None
        # with the compiled kernel a path that records its stability factorizes by the
        # compiled envelope Cholesky (LU of the LAPACK in use where K_ff is not positive
        # definite): one factorization serves the stability record and the next predictor
        self.cholesky = records_stability and kernel_in_use() == "numba"
        # the envelope of K_ff's lower triangle (dense where the pattern is not known)
        self.first = self.blocks.first if self.blocks is not None else np.zeros(len(free), int)
        # ... and the whole corrector of a Newton step compiled (see newton_iterations)
        self.compiled_newton = self.cholesky and self.blocks is not None
        self._cached = None
        self._pending = None  # (K, L): the envelope factor of K from newton_iterations

    def assemble(self, u: np.ndarray):
        if self.blocks is not None:
            f, Kff, Kfp = self.structure._force_and_blocks(u, self.blocks)
            return f, (Kff, Kfp)
        if self.dense:
            f, Kd = self.structure.force_and_stiffness(u, dense=True)
            return f, (Kd[np.ix_(self.free, self.free)], Kd[np.ix_(self.free, self.pres)])
        return self.structure.force_and_stiffness(u)

    def newton_iterations(
        self,
        u: np.ndarray,
        f_target: np.ndarray,
        rtol: float,
        atol: float,
        max_iterations: int,
        max_correction: float,
    ):
        """The corrector of a Newton step in one compiled call
        (:func:`bar_hinge._compiled.newton_iterations`; only where ``compiled_newton``):
        ``(outcome, iteration, residual, f, K)``, ``u`` updated in place.  The factor of a
        converged ``K_ff`` is kept for its stability record and the next predictor."""
        s = self.structure
        blocks = self.blocks
        nf, npres = blocks.n_free, blocks.n_prescribed
        outcome, it, res, f, out, L, status = _compiled_module().newton_iterations(
            s.nodes,
            s.bars,
            s.rest_length,
            s.axial_rigidity,
            s.hinges,
            s.rest_angle,
            s._hinge_rotational_stiffness,
            s._assembly.force_index,
            blocks.index,
            nf,
            npres,
            self.first,
            self.free,
            u,
            f_target,
            float(rtol),  # one compiled signature whatever number types the caller passed
            float(atol),
            int(max_iterations),
            float(max_correction),
        )
        K = (out[: nf * nf].reshape(nf, nf), out[nf * nf : nf * (nf + npres)].reshape(nf, npres))
        if outcome == _CONVERGED and status == 0:
            self._pending = (K, L)
        return outcome, it, res, f, K

    def coupling(self, K, du_p: np.ndarray) -> np.ndarray:
        """``K_fp du_p`` [N]."""
        if self.dense:
            return K[1] @ du_p
        return K[self.free][:, self.pres] @ du_p

    def solve(self, K, b: np.ndarray, step: int, iteration: int, residual: float, lam: float):
        """``K_ff^-1 b`` for one (n_f,) or several (n_f, k) right-hand sides."""
        return self._factor(K, step, iteration, residual, lam)[0](b)

    def positive_definite(
        self, K, step: int = 0, iteration: int = 0, residual: float = 0.0, lam: float = 0.0
    ) -> bool | None:
        """Whether ``K_ff`` is positive definite (a Cholesky factorization succeeds); None for
        a sparse tangent (not checked)."""
        if not self.dense:
            return None
        if not self.cholesky and _BACKEND[-1] == "numpy":
            Kff = K[0]
            if Kff.size == 0:
                return True
            if not np.all(np.isfinite(Kff)):
                return False
            try:
                np.linalg.cholesky(Kff)
            except np.linalg.LinAlgError:
                return False
            return True
        return self._factor(K, step, iteration, residual, lam)[1]

    def _factor(self, K, step: int, iteration: int, residual: float, lam: float):
        """``(solve, positive_definite)`` of ``K_ff``; the last factorization is kept, so that
        the stability check and the next predictor at a converged state share one."""
        cached = self._cached
        if cached is not None and cached[0] is K:
            return cached[1]

        def singular(exc: Exception) -> ConvergenceError:
            return ConvergenceError(
                f"singular tangent stiffness on the free DOFs ({exc})",
                step=step,
                iteration=iteration,
                residual=residual,
                load_factor=lam,
            )

        try:
            solve, pd = self._factorization(K)
        except (np.linalg.LinAlgError, RuntimeError, ValueError) as exc:
            raise singular(exc) from exc

        def checked(b: np.ndarray) -> np.ndarray:
            try:
                x = solve(b)
                if not np.all(np.isfinite(x)):
                    raise np.linalg.LinAlgError("non-finite solution")
            except (np.linalg.LinAlgError, RuntimeError, ValueError) as exc:
                raise singular(exc) from exc
            return x

        self._cached = (K, (checked, pd))
        return checked, pd

    def _factorization(self, K):
        """``(solve, positive_definite)`` of ``K_ff`` by the solver that fits the tangent:
        SuperLU (sparse), the compiled envelope Cholesky (see ``cholesky``) or the dense
        LAPACK in use.  Raises what the factorization raises for a singular ``K_ff``."""
        if not self.dense:
            from scipy.sparse.linalg import splu

            return splu(K[self.free][:, self.free].tocsc()).solve, None
        if K[0].size == 0:  # every DOF constrained
            return (lambda b: np.zeros(np.shape(b))), True
        if self.cholesky:
            pending = self._pending
            L = pending[1] if pending is not None and pending[0] is K else None
            return _cholesky_factor(K[0], self.first, L)
        if _BACKEND[-1] == "numpy":
            Kff = K[0]
            return (lambda b: np.linalg.solve(Kff, b)), None
        return _scipy_factor(K[0])

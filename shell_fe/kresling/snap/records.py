"""The records of the FE snap's path: the branch switch records, the check of a resumed
force and the energy probe by region and term."""

from __future__ import annotations

import numpy as np

from .options import TERMS


def _switch_record(u: float, force: float, neg: int, amplitude: float, failure) -> dict:
    """The start of a switch record: the state before it (shortening ``u`` [m], force
    [N], negative pivots), the perturbation amplitude [m] and the failure it follows."""
    return {
        "u_mm": 1e3 * u,
        "F_before_N": force,
        "negative_pivots_before": int(neg),
        "amplitude_mm": 1e3 * amplitude,
        "after_failure": failure,
    }


def _record_descent(record, res, **more) -> dict:
    """``record`` with the outcome of the switch's descent ``res`` and ``more`` keys."""
    record.update(
        converged=res.converged,
        iterations=res.iterations,
        sign=res.sign,
        energy_before_J=res.energy_start,
        energy_after_J=res.energy_end,
        **more,
    )
    return record


def _record_landing(record, res, problem, shortening, force_of) -> dict:
    """``record`` completed by the converged descent ``res`` that ended the switch at the
    state of ``problem`` (its negative pivots those of the descent's last, unshifted
    factorization there: 0, the condition of its convergence)."""
    return _record_descent(
        record,
        res,
        reason="",
        negative_pivots=int(res.negative_pivots),
        F_after_N=force_of(problem),
        u_after_mm=1e3 * shortening(problem),
    )


def _check_resumed_force(force: float, stored, path) -> None:
    """The force of the resumed state must be the checkpoint's last one (a state that was
    put back wrongly is caught here, not as a path that goes on from elsewhere)."""
    stored = np.asarray(stored, dtype=float)
    scale = max(float(np.max(np.abs(stored), initial=0.0)), 1e-12)
    if not abs(force - float(stored[-1])) <= 1e-9 * scale:
        raise ValueError(
            f"checkpoint {path}: the resumed state has the force {force:.12g} N, the file "
            f"{float(stored[-1]):.12g} N; it does not describe this scene"
        )


class _EnergyProbe:
    """Strain energy by region and term of a :class:`NonlinearShell` state (compiled once)."""

    def __init__(self, problem, tags: dict) -> None:
        import dolfinx_solver  # noqa: F401
        import ufl
        from dolfinx import fem

        from ...element.kinematics import nonlinear_energy
        from ...jit import nonlinear_jit_options

        msh = problem.shell_mesh.mesh
        Q = fem.functionspace(msh, ("DG", 0))
        q = ufl.TestFunction(Q)
        energy = nonlinear_energy(problem.w, msh, problem.fields, problem.options)
        self.forms = {}
        for term in TERMS:
            integrand = 0
            for itg in energy[term].integrals():
                integrand = integrand + itg.integrand() * q * ufl.dx(
                    domain=msh, metadata=itg.metadata()
                )
            self.forms[term] = fem.form(integrand, jit_options=nonlinear_jit_options())
        n_local = msh.topology.index_map(2).size_local
        mt = problem.shell_mesh.cell_tags
        cell_tag = np.zeros(n_local, dtype=np.int64)
        sel = mt.indices < n_local
        cell_tag[mt.indices[sel]] = mt.values[sel]
        self.n_local = n_local
        self.regions = (
            "facet",
            "crease_valley",
            "crease_facet_polygon",
            "crease_mountain",
            "polygon",
        )
        region_of = {}
        for name, tag in tags.items():
            region_of[tag] = (
                "polygon" if name.startswith(("end_polygon", "middle_polygon")) else name
            )
        self.masks = [
            np.isin(cell_tag, [t for t, r in region_of.items() if r == region])
            for region in self.regions
        ]
        self.comm = msh.comm

    def __call__(self) -> np.ndarray:
        from dolfinx.fem import assemble_vector

        out = np.zeros((len(self.regions), len(TERMS)))
        for j, term in enumerate(TERMS):
            vec = assemble_vector(self.forms[term])
            e = vec.array[: self.n_local]
            for i, m in enumerate(self.masks):
                out[i, j] = float(e[m].sum())
        return self.comm.allreduce(out)

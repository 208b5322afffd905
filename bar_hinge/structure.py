"""A general bar-hinge structure: nodes, bars and rotational hinges, with sparse assembly.

Nothing here knows about Kresling origami; :mod:`bar_hinge.kresling` builds
structures from a design.  Displacements ``u`` are flat arrays of length
``3 n_nodes`` ordered node by node (``[u_x0, u_y0, u_z0, u_x1, ...]``).

Assembly (docs/performance.md)
    The scatter indices from the element arrays to the global vector and matrices depend
    only on the topology (node count, bars, hinges), so they are built once per topology and
    shared by every structure with the same one (the two states of a design, every design of
    a sweep with the same ``N``); the CSR pattern is built only when a sparse matrix is
    asked for.  ``scipy.sparse`` is imported only then, so that a dense solve needs numpy
    alone.

Element kernels (docs/performance.md)
    The assembly computes the element forces and stiffnesses either with the vectorized numpy
    kernels of :mod:`bar_hinge.elements` (``"numpy"``, the default, needs nothing else) or
    with one compiled loop over the elements that adds every entry straight into its slot
    (``"numba"``, :mod:`bar_hinge._compiled`, the optional ``fast`` extra; with it a
    displacement-controlled path also runs its Newton corrector compiled, see
    :mod:`bar_hinge.solvers`).  The two agree to round-off.  The compiled kernel pays off
    over many solves: importing numba and loading the kernel cost about 0.5-0.7 s of CPU per
    process (a fresh ``kresling bend`` takes 0.13-0.18 s in all), its first compilation
    about 3.5-5 s once per checkout (cached in ``__pycache__``).  So it is never chosen
    implicitly for one solve:
    ``KRESLING_KERNEL=numba`` (or ``auto``: numba if installed, else numpy) when this module
    is imported sets the process default, :func:`element_kernel` chooses inside a block (the
    sweep evaluates its designs inside ``element_kernel("auto")``).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .elements import (
    _bar_force_stiffness,
    _hinge_force_stiffness,
    bar_energy_force_stiffness,
    bar_strain,
    dihedral_angle,
    hinge_energy_force_stiffness,
)

if TYPE_CHECKING:
    import scipy.sparse as sp

__all__ = ["KERNELS", "BarHingeStructure", "StructureError", "element_kernel", "kernel_in_use"]

#: The element kernels (see the module docstring).
KERNELS = ("numpy", "numba")


class StructureError(ValueError):
    """Inconsistent structure definition."""


def _resolve_kernel(name: str, origin: str) -> str:
    """``"numpy"`` or ``"numba"`` for a requested kernel (``"auto"``: numba if installed)."""
    if name == "auto":
        from importlib.util import find_spec

        return "numba" if find_spec("numba") is not None else "numpy"
    if name not in KERNELS:
        raise ValueError(f"{origin} must be 'numpy', 'numba' or 'auto', got {name!r}")
    if name == "numba":
        from importlib.util import find_spec

        if find_spec("numba") is None:
            raise ValueError(
                f"{origin} = 'numba' needs numba (pip install 'kresling[fast]'); "
                "use 'numpy' or 'auto'"
            )
    return name


#: The element kernel in use, last entry (see :func:`element_kernel`); the process default
#: from ``KRESLING_KERNEL`` when this module is imported, else numpy.
_KERNEL = [_resolve_kernel(os.environ.get("KRESLING_KERNEL", "numpy"), "KRESLING_KERNEL")]
_COMPILED: list = []


def kernel_in_use() -> str:
    """The element kernel of the assembly now: ``"numpy"`` or ``"numba"``."""
    return _KERNEL[-1]


@contextmanager
def element_kernel(kernel: str) -> Iterator[str]:
    """Assemble with the ``"numpy"`` or the ``"numba"`` (compiled) element kernel in the block.

    ``"auto"``: numba if it is installed, else numpy.  Yields the kernel chosen.  The
    compiled kernel is imported (and, the first time in a checkout, compiled: about 3.5 s) on
    entering the block, so that no solve inside it pays for that.  Outside the block the
    process default holds (``KRESLING_KERNEL`` at import, else numpy).

    Raises
    ------
    ValueError
        For another name, or ``"numba"`` without numba installed.
    """
    name = _resolve_kernel(kernel, "kernel")
    if name == "numba":
        _compiled_assemble()
    _KERNEL.append(name)
    try:
        yield name
    finally:
        _KERNEL.pop()


def _compiled_assemble():
    """The compiled assembly (imports numba and loads or compiles the kernel once)."""
    return _compiled_module().assemble


def _compiled_module():
    """:mod:`bar_hinge._compiled`, its functions loaded (numba imported, the kernels loaded
    from the cache or compiled, once per process)."""
    if not _COMPILED:
        from . import _compiled

        _compiled.load()
        _compiled.load_envelope_cholesky()
        _compiled.load_newton_iterations()
        _COMPILED.append(_compiled)
    return _COMPILED[0]


@dataclass(frozen=True, eq=False)
class BarHingeStructure:
    """Pin-jointed bars plus rotational springs between pairs of triangles.

    Parameters
    ----------
    nodes : (n_nodes, 3) array
        Reference node positions [m].
    bars : (n_bars, 2) int array
        End nodes of each bar.
    axial_rigidity : (n_bars,) array
        ``EA`` of each bar [N].
    hinges : (n_hinges, 4) int array
        ``(i, j, k, l)`` with the axis ``j - k`` and wing nodes ``i``, ``l``.
    hinge_stiffness : (n_hinges,) array
        Rotational stiffness per unit length [N m/(rad m)].
    rest_angle : (n_hinges,) array, optional
        Rest dihedral angles [rad]; by default the angles of the reference nodes,
        which makes the reference configuration stress-free.
    bar_category, hinge_category : (n,) int arrays, optional
        Integer labels (e.g. valley, mountain) with names in ``category_names``.
    category_names : dict, optional
        ``{"bar": {code: name}, "hinge": {code: name}}``.
    """

    nodes: np.ndarray
    bars: np.ndarray
    axial_rigidity: np.ndarray
    hinges: np.ndarray
    hinge_stiffness: np.ndarray
    rest_angle: np.ndarray | None = None
    bar_category: np.ndarray | None = None
    hinge_category: np.ndarray | None = None
    category_names: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        nodes = np.ascontiguousarray(self.nodes, dtype=float)
        if nodes.ndim != 2 or nodes.shape[1] != 3:
            raise StructureError(f"nodes must have shape (n, 3), got {nodes.shape}")
        if not np.all(np.isfinite(nodes)):
            raise StructureError("nodes contain NaN or inf")
        n = nodes.shape[0]
        bars = np.asarray(self.bars, dtype=np.int64).reshape(-1, 2)
        hinges = np.asarray(self.hinges, dtype=np.int64).reshape(-1, 4)
        for name, idx in (("bars", bars), ("hinges", hinges)):
            if idx.size and (idx.min() < 0 or idx.max() >= n):
                raise StructureError(f"{name} refer to nodes outside 0..{n - 1}")
        ea = np.broadcast_to(np.asarray(self.axial_rigidity, dtype=float), (len(bars),)).copy()
        kh = np.broadcast_to(np.asarray(self.hinge_stiffness, dtype=float), (len(hinges),)).copy()
        if np.any(ea < 0) or not np.all(np.isfinite(ea)):
            raise StructureError("axial_rigidity must be finite and >= 0 N")
        if np.any(kh < 0) or not np.all(np.isfinite(kh)):
            raise StructureError("hinge_stiffness must be finite and >= 0 N/rad")
        rest_length = np.linalg.norm(nodes[bars[:, 1]] - nodes[bars[:, 0]], axis=1)
        if np.any(rest_length <= 0):
            raise StructureError("a bar has zero length")
        hinge_length = np.linalg.norm(nodes[hinges[:, 1]] - nodes[hinges[:, 2]], axis=1)
        if self.rest_angle is None:
            rest = dihedral_angle(nodes, hinges) if len(hinges) else np.zeros(0)
        else:
            rest = np.broadcast_to(np.asarray(self.rest_angle, dtype=float), (len(hinges),)).copy()
        set_ = object.__setattr__
        set_(self, "nodes", nodes)
        set_(self, "bars", bars)
        set_(self, "hinges", hinges)
        set_(self, "axial_rigidity", ea)
        set_(self, "hinge_stiffness", kh)
        set_(self, "rest_angle", rest)
        for name, size in (("bar_category", len(bars)), ("hinge_category", len(hinges))):
            value = getattr(self, name)
            set_(
                self,
                name,
                np.zeros(size, dtype=np.int64)
                if value is None
                else np.asarray(value, dtype=np.int64).reshape(size),
            )
        set_(self, "rest_length", rest_length)
        set_(self, "hinge_length", hinge_length)
        set_(self, "_hinge_rotational_stiffness", kh * hinge_length)  # k L [N m/rad]
        set_(self, "_assembly", _AssemblyPattern.build(n, bars, hinges))

    # ------------------------------------------------------------------ sizes
    @property
    def n_nodes(self) -> int:
        return self.nodes.shape[0]

    @property
    def n_dofs(self) -> int:
        return 3 * self.nodes.shape[0]

    def positions(self, u: np.ndarray | None = None) -> np.ndarray:
        """Current node positions ``X + u`` [m], shape (n_nodes, 3)."""
        if u is None:
            return self.nodes.copy()
        return self.nodes + np.asarray(u, dtype=float).reshape(-1, 3)

    # ----------------------------------------------------------------- physics
    def energy(self, u: np.ndarray) -> float:
        """Total strain energy [J] at displacement ``u`` [m]."""
        x = self.positions(u)
        eb, _, _ = bar_energy_force_stiffness(
            x, self.bars, self.rest_length, self.axial_rigidity, want_stiffness=False
        )
        eh = 0.0
        if len(self.hinges):
            e, _, _, _ = hinge_energy_force_stiffness(
                x,
                self.hinges,
                self.rest_angle,
                self.hinge_stiffness * self.hinge_length,
                want_stiffness=False,
            )
            eh = e.sum()
        return float(eb.sum() + eh)

    def internal_force(self, u: np.ndarray) -> np.ndarray:
        """Internal force vector ``dE/du`` [N]."""
        return self.force_and_stiffness(u, want_stiffness=False)[0]

    def force_and_stiffness(
        self, u: np.ndarray, want_stiffness: bool = True, dense: bool = False
    ) -> tuple[np.ndarray, sp.csr_matrix | np.ndarray | None]:
        """Internal force [N] and tangent stiffness [N/m] at ``u``.

        The stiffness is sparse (CSR), or a dense array with ``dense=True`` (the same
        entries, scattered straight into an ``(n_dofs, n_dofs)`` array; cheaper for the
        small systems that are solved densely).
        """
        x = self.positions(u)
        pat = self._assembly
        if not want_stiffness:
            _, fb, _ = bar_energy_force_stiffness(
                x, self.bars, self.rest_length, self.axial_rigidity, False
            )
            fh = np.zeros((0, 12))
            if len(self.hinges):
                _, fh, _, _ = hinge_energy_force_stiffness(
                    x, self.hinges, self.rest_angle, self.hinge_stiffness * self.hinge_length, False
                )
            force = np.bincount(
                pat.force_index,
                weights=np.concatenate([fb.ravel(), fh.ravel()]),
                minlength=self.n_dofs,
            )
            return force, None
        n = self.n_dofs
        if dense:
            force, Kd = self._force_and_scatter(x, pat.dense_index, n * n)
            return force, Kd.reshape(n, n)
        import scipy.sparse as sp

        csr = pat.csr()
        force, values = self._force_and_scatter(x, csr.slot, csr.nnz)
        K = sp.csr_matrix((values, csr.indices, csr.indptr), shape=(self.n_dofs, self.n_dofs))
        return force, K

    def _force_and_scatter(
        self, x: np.ndarray, index: np.ndarray, size: int
    ) -> tuple[np.ndarray, np.ndarray]:
        """Global internal force [N] and the element stiffness entries [N/m] summed into
        ``size`` slots by ``index`` (ordered as :attr:`_AssemblyPattern.dense_index`), with
        the kernel in use."""
        if _KERNEL[-1] == "numba":
            return _compiled_assemble()(
                x,
                self.bars,
                self.rest_length,
                self.axial_rigidity,
                self.hinges,
                self.rest_angle,
                self._hinge_rotational_stiffness,
                self._assembly.force_index,
                index,
                self.n_dofs,
                size,
            )
        force, data = self._force_and_element_stiffness(x)
        return force, np.bincount(index, weights=data, minlength=size)

    def _force_and_element_stiffness(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Global internal force [N] and the element stiffness entries [N/m], flat.

        The entries are ordered as :attr:`_AssemblyPattern.dense_index`: every bar's 6 x 6
        matrix row by row, then every hinge's 12 x 12 matrix.
        """
        pat = self._assembly
        nb = 36 * len(self.bars)
        data = np.empty(nb + 144 * len(self.hinges))  # the kernels write into it
        fb, _ = _bar_force_stiffness(
            x, self.bars, self.rest_length, self.axial_rigidity, out=data[:nb]
        )
        if len(self.hinges):
            fh, _ = _hinge_force_stiffness(
                x,
                self.hinges,
                self.rest_angle,
                self._hinge_rotational_stiffness,
                out=data[nb:],
            )
            weights = np.concatenate([fb.ravel(), fh.ravel()])
        else:
            weights = fb.ravel()
        force = np.bincount(pat.force_index, weights=weights, minlength=self.n_dofs)
        return force, data

    def _blocks(self, free: np.ndarray, prescribed: np.ndarray) -> _BlockPattern:
        """Scatter indices into the free-free and free-prescribed blocks (cached per DOF sets)."""
        key = (free.tobytes(), prescribed.tobytes())
        cache = self._assembly.blocks
        if key not in cache:
            if len(cache) >= 16:
                cache.clear()
            cache[key] = _BlockPattern.build(self._assembly, self.n_dofs, free, prescribed)
        return cache[key]

    def _force_and_blocks(
        self, u: np.ndarray, blocks: _BlockPattern
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Internal force [N] and the tangent blocks ``K_ff``, ``K_fp`` [N/m] at ``u``.

        The same entries as ``force_and_stiffness(u, dense=True)`` restricted to the rows of
        the free DOFs, scattered straight into the two blocks (the constrained rows are
        never formed).
        """
        nf, npres = blocks.n_free, blocks.n_prescribed
        force, out = self._force_and_scatter(self.positions(u), blocks.index, nf * (nf + npres) + 1)
        Kff = out[: nf * nf].reshape(nf, nf)
        Kfp = out[nf * nf : nf * (nf + npres)].reshape(nf, npres)
        return force, Kff, Kfp

    def bar_strains(self, u: np.ndarray) -> np.ndarray:
        """Green-Lagrange strain of every bar [-]."""
        return bar_strain(self.positions(u), self.bars, self.rest_length)

    def fold_angles(self, u: np.ndarray) -> np.ndarray:
        """Dihedral angle of every hinge [rad], unwrapped around its rest angle."""
        return dihedral_angle(self.positions(u), self.hinges, reference=self.rest_angle)


#: Assembly patterns by topology, shared by structures with the same one (bounded).
_PATTERNS: dict[tuple, _AssemblyPattern] = {}
_MAX_PATTERNS = 64


class _AssemblyPattern:
    """Precomputed scatter indices from element arrays to the global vector and matrices.

    ``force_index`` and ``dense_index`` are built at once; the CSR pattern (a sort of every
    entry) on the first sparse assembly, and block patterns per set of free DOFs.
    """

    def __init__(self, n_nodes: int, bars: np.ndarray, hinges: np.ndarray) -> None:
        offs = np.arange(3)
        bar_dofs = (3 * bars[:, :, None] + offs).reshape(len(bars), 6)
        hinge_dofs = (3 * hinges[:, :, None] + offs).reshape(len(hinges), 12)
        self.n = 3 * n_nodes
        self.force_index = np.concatenate([bar_dofs.ravel(), hinge_dofs.ravel()])
        self.rows = np.concatenate(
            [np.repeat(bar_dofs, 6, axis=1).ravel(), np.repeat(hinge_dofs, 12, axis=1).ravel()]
        )
        self.cols = np.concatenate(
            [np.tile(bar_dofs, (1, 6)).ravel(), np.tile(hinge_dofs, (1, 12)).ravel()]
        )
        self.dense_index = self.rows * self.n + self.cols
        self._csr: _CsrPattern | None = None
        self.blocks: dict[tuple[bytes, bytes], _BlockPattern] = {}

    @classmethod
    def build(cls, n_nodes: int, bars: np.ndarray, hinges: np.ndarray) -> _AssemblyPattern:
        """The pattern of this topology, from the cache if another structure has it."""
        key = (n_nodes, bars.tobytes(), hinges.tobytes())
        pattern = _PATTERNS.get(key)
        if pattern is None:
            if len(_PATTERNS) >= _MAX_PATTERNS:
                _PATTERNS.pop(next(iter(_PATTERNS)))
            pattern = _PATTERNS[key] = cls(n_nodes, bars, hinges)
        return pattern

    def csr(self) -> _CsrPattern:
        if self._csr is None:
            self._csr = _CsrPattern.build(self.n, self.dense_index)
        return self._csr


@dataclass(frozen=True)
class _CsrPattern:
    """The CSR pattern of the global matrix and the slot of every element entry in it."""

    slot: np.ndarray
    indptr: np.ndarray
    indices: np.ndarray
    nnz: int

    @classmethod
    def build(cls, n: int, key: np.ndarray) -> _CsrPattern:
        unique, slot = np.unique(key, return_inverse=True)
        urows = unique // n
        ucols = unique % n
        indptr = np.zeros(n + 1, dtype=np.int64)
        np.add.at(indptr, urows + 1, 1)
        indptr = np.cumsum(indptr)
        return cls(slot, indptr, ucols.astype(np.int64), len(unique))


@dataclass(frozen=True)
class _BlockPattern:
    """Where every element entry goes in ``[K_ff (n_f x n_f) | K_fp (n_f x n_p) | dump]``.

    Entries in a constrained row, or in a fixed column, go to the single dump slot at the end.
    """

    index: np.ndarray
    n_free: int
    n_prescribed: int
    #: ``first[i]``: the first column of row ``i`` of ``K_ff`` that any element fills (the
    #: envelope of its lower triangle, for :func:`bar_hinge._compiled.envelope_cholesky`)
    first: np.ndarray

    @classmethod
    def build(
        cls, pattern: _AssemblyPattern, n: int, free: np.ndarray, prescribed: np.ndarray
    ) -> _BlockPattern:
        nf, npres = len(free), len(prescribed)
        free_pos = np.full(n, -1, dtype=np.int64)
        free_pos[free] = np.arange(nf)
        pres_pos = np.full(n, -1, dtype=np.int64)
        pres_pos[prescribed] = np.arange(npres)
        r = free_pos[pattern.rows]
        cf = free_pos[pattern.cols]
        cp = pres_pos[pattern.cols]
        index = np.full(len(r), nf * (nf + npres), dtype=np.int64)
        ff = (r >= 0) & (cf >= 0)
        index[ff] = r[ff] * nf + cf[ff]
        fp = (r >= 0) & (cp >= 0)
        index[fp] = nf * nf + r[fp] * npres + cp[fp]
        first = np.arange(nf)
        np.minimum.at(first, r[ff], cf[ff])
        return cls(index, nf, npres, first)

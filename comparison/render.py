"""Off-screen pictures of the module (pyvista) and the VTK files behind them."""

from __future__ import annotations

import base64
from pathlib import Path

import numpy as np

from bar_hinge.bend import three_point_bend
from bar_hinge.design import KreslingDesign


def _plotter(pv):
    p = pv.Plotter(off_screen=True, window_size=(720, 480))
    p.set_background("white")
    return p


def _surface(pv, points: np.ndarray, triangles: np.ndarray):
    faces = np.hstack([np.full((len(triangles), 1), 3), triangles]).ravel()
    return pv.PolyData(points * 1e3, faces)  # mm


def _shot(p, path: Path, title: str) -> dict:
    # the assembly axis (z) horizontal, the load direction (-y) pointing down
    p.view_vector((1.0, 0.35, 0.3), viewup=(0.0, 1.0, 0.0))
    p.camera.zoom(1.15)
    p.add_text(title, font_size=9, color="black")
    path.parent.mkdir(parents=True, exist_ok=True)
    p.screenshot(str(path))
    p.close()
    uri = "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode()
    return {"title": title, "path": str(path.name), "data_uri": uri}


def render_module_pictures(
    design: KreslingDesign, fig_dir: Path, vtk_dir: Path, *, fe: bool = False, quick: bool = False
) -> list[dict]:
    """Undeformed and deformed (5 mm bend) two-module assemblies at both states.

    Writes the PNGs to ``fig_dir`` and the bar-hinge (reference and deformed) and FE
    (mesh with regions, displacement of the linear solution for y = 1 mm as point data)
    shapes to ``vtk_dir``.  Returns ``[{"title", "path", "data_uri"}, ...]``.
    """
    import pyvista as pv
    import vtk

    from meshes.export import write_bar_hinge

    vtk.vtkObject.GlobalWarningDisplayOff()  # "bad X server connection" on headless machines
    pv.OFF_SCREEN = True
    vtk_dir.mkdir(parents=True, exist_ok=True)
    pics = []
    for state in (1, 0):
        r = three_point_bend(design, state)
        a = r.assembly
        s = a.structure
        u = r.path.displacements[-1]
        write_bar_hinge(s, vtk_dir / f"bar_hinge_bend_state{state}_reference.vtu")
        write_bar_hinge(s, vtk_dir / f"bar_hinge_bend_state{state}_deformed.vtu", u=u)
        p = _plotter(pv)
        ref = _surface(pv, s.nodes, a.triangles)
        cur = _surface(pv, s.positions(u), a.triangles)
        disp = np.linalg.norm(u.reshape(-1, 3), axis=1) * 1e3
        cur.point_data["|u| [mm]"] = disp
        p.add_mesh(ref, style="wireframe", color="gray", opacity=0.35)
        p.add_mesh(
            cur,
            scalars="|u| [mm]",
            cmap="viridis",
            show_edges=True,
            scalar_bar_args={"title": "|u| [mm]", "color": "black"},
        )
        pics.append(
            _shot(
                p,
                fig_dir / f"bar_hinge_state{state}.png",
                f"bar-hinge, state ({state}): reference (grey) and deformed at "
                f"y = 5 mm (true scale)",
            )
        )
    if fe:
        from shell_fe.kresling.bend import MESH_LEVELS, kresling_bend_fe, mesh_level_kwargs

        level = mesh_level_kwargs(MESH_LEVELS["quick" if quick else "full"][0])
        for state in (1, 0):
            path = vtk_dir / f"fe_bend_state{state}_deformed.vtu"
            r = kresling_bend_fe(design, state, strip_width=1e-3, vtk_path=path, **level)
            grid = pv.read(path)
            grid.points *= 1e3  # mm
            # the linear FE solution is for y = 1 mm: scale to the 5 mm of the bend
            grid.point_data["u_5mm"] = 5.0 * 1e3 * np.asarray(grid.point_data["displacement"])
            warped = grid.warp_by_vector("u_5mm", factor=1.0)
            warped.point_data["|u| [mm]"] = np.linalg.norm(grid.point_data["u_5mm"], axis=1)
            p = _plotter(pv)
            p.add_mesh(grid, style="wireframe", color="gray", opacity=0.15)
            p.add_mesh(
                warped,
                scalars="|u| [mm]",
                cmap="viridis",
                scalar_bar_args={"title": "|u| [mm]", "color": "black"},
            )
            pics.append(
                _shot(
                    p,
                    fig_dir / f"fe_state{state}.png",
                    f"shell FE (linear), state ({state}): deformed at y = 5 mm, "
                    f"{r.n_triangles} triangles, K_B = {r.K_B:.3g} N m/rad",
                )
            )
    return pics

"""Scene files: parsing, errors that name the key and the line, and `kresling run`."""

from __future__ import annotations

import json

import pytest

from comparison.cli import main
from comparison.scene import SceneError, default_scenes, parse_scene

GOOD = """
name = "t"
[design]
N = 8
lam = 0.8
L0_mm = 15
R_mm = 30

[[case]]
test = "bend"
states = [0, 0]

[models.bar_hinge]
steps = 2
"""


def test_default_scenes_are_the_four_table_designs():
    scenes = default_scenes()
    keys = sorted((s.design.N, s.design.lam, round(s.design.L0 * 1e3)) for s in scenes)
    assert keys == [(4, 0.7, 30), (8, 0.8, 15), (8, 0.8, 30), (10, 0.9, 15)]
    for s in scenes:
        assert s.bar_hinge is not None
        assert s.shell_fe is not None
        assert {c.test for c in s.cases} == {"bend", "snap"}


def test_parse_good_scene():
    s = parse_scene(GOOD)
    assert pytest.approx(0.015) == s.design.L0
    assert s.cases[0].states == (0, 0)
    assert s.bar_hinge.steps == 2
    assert s.shell_fe is None


@pytest.mark.parametrize(
    ("change", "key", "line"),
    [
        (("lam = 0.8", "lam = 0.4"), "design.lam", 5),
        (("steps = 2", "steps = 0"), "models.bar_hinge.steps", 14),
        (("states = [0, 0]", "states = [0, 1]"), "case.states", 11),
        (("states = [0, 0]", "states = [0, 2]"), "case.states", 11),
        (("states = [0, 0]", "states = [0.0, 0.0]"), "case.states", 11),  # like N = 8.0
        (("N = 8", "N = 8.0"), "design.N", 4),
        (('test = "bend"', 'test = "twist"'), "case.test", 10),
        (("steps = 2", "steps = 2\nsupport = 'glue'"), "models.bar_hinge.support", 15),
        (("R_mm = 30", "R_mm = 30\ncolour = 1"), "design.colour", 8),
    ],
)
def test_errors_name_the_key_and_line(change, key, line):
    text = GOOD.replace(*change)
    with pytest.raises(SceneError) as info:
        parse_scene(text, "scene.toml")
    msg = str(info.value)
    assert f"key '{key}'" in msg
    assert f"scene.toml:{line}:" in msg


def test_invalid_toml():
    with pytest.raises(SceneError, match="invalid TOML"):
        parse_scene("name = ", "x.toml")


def test_run_writes_outputs_and_matches_bend_command(tmp_path, capsys):
    scene = tmp_path / "s.toml"
    scene.write_text(GOOD)
    assert main(["run", str(scene), "--out", str(tmp_path / "out"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert (tmp_path / "out" / "results.json").exists()
    assert (tmp_path / "out" / "cases.csv").exists()
    k_scene = out["cases"][0]["K_B_Nm_per_rad"]
    assert (
        main(
            [
                "bend",
                "--N",
                "8",
                "--lam",
                "0.8",
                "--L0",
                "15",
                "--state",
                "0",
                "--steps",
                "2",
                "--json",
            ]
        )
        == 0
    )
    k_cli = json.loads(capsys.readouterr().out)["K_B_Nm_per_rad"]
    assert k_scene == k_cli


def test_run_bad_scene_is_one_line(tmp_path, capsys):
    scene = tmp_path / "bad.toml"
    scene.write_text(GOOD.replace("N = 8", "N = 2"))
    assert main(["run", str(scene), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "design.N" in err[0]
    assert "bad.toml:4" in err[0]


def test_run_missing_file(tmp_path, capsys):
    assert main(["run", str(tmp_path / "nope.toml"), "--out", str(tmp_path / "o")]) == 2
    assert "cannot read" in capsys.readouterr().err


@pytest.mark.parametrize("depth", [9, 3000, 5000])
@pytest.mark.parametrize("kind", ["array", "inline table"])
def test_deeply_nested_scene_is_one_line(tmp_path, capsys, depth, kind):
    """Nesting is bounded (MAX_SCENE_DEPTH): no RecursionError however deep the file."""
    from comparison.scene.parse import MAX_SCENE_DEPTH

    opening, closing = ("[", "]") if kind == "array" else ("{a = ", "}")
    path = tmp_path / "deep.toml"
    path.write_text(GOOD + "extra = " + opening * depth + "1" + closing * depth + "\n")
    assert main(["run", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert f"nested deeper than {MAX_SCENE_DEPTH} levels" in err
    assert str(path) in err
    assert not (tmp_path / "o").exists()


def test_nesting_depth_of_the_shipped_scenes_is_within_the_bound():
    import tomllib
    from pathlib import Path

    from comparison.scene.parse import MAX_SCENE_DEPTH, _nesting_depth

    scenes = sorted((Path(__file__).parents[2] / "comparison" / "scenes").glob("*.toml"))
    assert scenes
    depths = [_nesting_depth(tomllib.loads(p.read_text())) for p in scenes]
    assert max(depths) == 3 < MAX_SCENE_DEPTH
    assert _nesting_depth({"a": [[1]], "b": 2}) == 2

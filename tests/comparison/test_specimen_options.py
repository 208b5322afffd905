"""``sections = "bar" | "specimen"``: scene parse-time checks and ``kresling bend --sections``."""

from __future__ import annotations

import json

import pytest

from comparison.cli import main
from comparison.scene import SceneError, parse_scene

SCENE = """
name = "t"
[design]
N = 8
lam = 0.8
L0_mm = 30
R_mm = 30

[[case]]
test = "bend"
states = [1, 1]

[models.shell_fe]
h_mm = 16
"""


def test_scene_sections_parsed():
    assert "sections" not in parse_scene(SCENE).shell_fe.extra
    s = parse_scene(SCENE + 'sections = "specimen"\n')
    assert s.shell_fe.extra["sections"] == "specimen"
    assert parse_scene(SCENE + 'sections = "bar"\nmembrane = "isotropic"\n').shell_fe.extra == {
        "sections": "bar",
        "membrane": "isotropic",
    }


@pytest.mark.parametrize(
    ("extra", "key", "match"),
    [
        ('sections = "paper"', "models.shell_fe.sections", "'bar' or 'specimen'"),
        ("sections = 1", "models.shell_fe.sections", "'bar' or 'specimen'"),
        (
            'sections = "specimen"\nmembrane = "bar"',
            "models.shell_fe.membrane",
            "bar' only",
        ),
    ],
)
def test_scene_sections_refused_at_parse_time(extra, key, match):
    with pytest.raises(SceneError, match=match) as info:
        parse_scene(SCENE + extra + "\n", "s.toml")
    assert f"key '{key}'" in str(info.value)
    assert "s.toml:" in str(info.value)


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["--sections", "specimen"], "--sections applies to --model shell-fe only"),
        pytest.param(  # refused once the FE is found installed: needs the fe extra
            ["--model", "shell-fe", "--sections", "specimen", "--bar-factor", "2e5"],
            "--bar-factor",
            marks=pytest.mark.fe,
        ),
    ],
)
def test_bend_sections_refused_in_one_line(argv, match, capsys):
    base = ["bend", "--N", "8", "--lam", "0.8", "--L0", "30", "--state", "1"]
    assert main(base + argv) == 2
    err = capsys.readouterr().err.strip()
    assert match in err
    assert len(err.splitlines()) == 1


@pytest.mark.fe
def test_bend_specimen_sections_linear_json(capsys):
    argv = ["bend", "--N", "8", "--lam", "0.8", "--L0", "30", "--state", "1", "--model"]
    argv += ["shell-fe", "--linear", "--h", "100", "--json"]
    assert main([*argv, "--sections", "specimen"]) == 0
    spec = json.loads(capsys.readouterr().out)
    assert main(argv) == 0
    bar = json.loads(capsys.readouterr().out)
    assert spec["sections"] == "specimen"
    assert bar["sections"] == "bar"
    # the paper sheet is far stiffer in-plane than the bar-consistent membrane
    assert spec["K_B_Nm_per_rad"] > 10 * bar["K_B_Nm_per_rad"]

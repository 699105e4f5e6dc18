"""`ivpc pickpos`: pickpos's options and output format, deterministic under a seed."""

from __future__ import annotations

import math
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.commands.pickpos import run as pickpos_command
from ivpc.fleet.pickpos import glibc_rand, pickpos
from ivpc.geometry import parse_polygon


def test_the_generator_is_the_c_librarys() -> None:
    # glibc's rand() after srand(1): the values every C programmer has seen
    values = glibc_rand(1)
    assert [next(values) for _ in range(3)] == [1804289383, 846930886, 1681692777]


def test_names_colors_and_speeds_as_launch_scripts_use_them() -> None:
    assert pickpos(["--amt=2", "--vnames"]) == (["abe", "ben"], 0)
    assert pickpos(["--amt=3", "--colors"]) == (["yellow", "red", "dodger_blue"], 0)
    assert pickpos(["--amt=2", "--spd=2:2"]) == (["2", "2"], 0)
    assert pickpos(["--amt=2", "-g2", "--vnames", "--vix=3"])[0] == ["dan", "ebb"]
    assert pickpos(["--amt=3", "--vnames=kobe,tom"])[0] == ["kobe", "tom", "cal"]
    assert pickpos(["--amt=2", "--grps=red,blue:alt"])[0] == ["red", "blue"]
    assert pickpos(["--amt=3", "--indices", "--vix=4"])[0] == ["4", "5", "6"]


def test_positions_with_headings_speeds_names_and_colors() -> None:
    lines, status = pickpos(["--amt=3", "--poly=0,0:50,0:50,50:0,50", "--hdg=-45:45", "--spd=1:5", "--vnames", "--colors"])
    assert status == 0 and len(lines) == 3
    for line, name in zip(lines, ["abe", "ben", "cal"], strict=True):
        fields = line.split(",")
        assert fields[0].startswith("x=") and fields[1].startswith("y=")
        assert fields[2].startswith("heading=") and fields[3].startswith("speed=") and fields[4] == name
        assert fields[5].startswith("color=")
    terse, _ = pickpos(["--amt=3", "--poly=0,0:50,0:50,50:0,50", "--hdg=-45:45", "--format=terse"])
    assert [t.split(",")[:2] for t in terse] == [[f.split("=")[1] for f in line.split(",")[:2]] for line in lines]


def test_the_same_seed_gives_the_same_picks_and_another_seed_others() -> None:
    args = ["--amt=4", "--poly=pavlab", "--hdg=0:359"]
    assert pickpos(args, seed=7) == pickpos(args, seed=7)
    assert pickpos(args, seed=7) != pickpos(args, seed=8)


@settings(max_examples=40, deadline=None)
@given(amt=st.integers(1, 8), seed=st.integers(0, 2**31), size=st.integers(20, 200))
def test_polygon_points_are_inside_and_apart(amt: int, seed: int, size: int) -> None:
    spec = f"0,0:{size},0:{size},{size}:0,{size}"
    lines, status = pickpos([f"--amt={amt}", f"--poly={spec}", "--buffer=10"], seed=seed)
    assert status == 0 and len(lines) == amt
    polygon = parse_polygon(spec).value  # type: ignore[union-attr]
    points = [tuple(float(p.split("=")[1]) for p in line.split(",")) for line in lines]
    assert all(polygon.contains(x, y) for x, y in points)
    # the buffer is lowered only when the points do not fit at 10 m
    if size >= 100 and amt <= 4:
        assert all(math.dist(a, b) >= 10 - 1e-9 for i, a in enumerate(points) for b in points[i + 1:])


def test_circle_quirk_and_relative_headings() -> None:
    # pickpos ignores --circle's values: x=10, y=20, radius 50
    lines, _ = pickpos(["--amt=4", "--circle=x=0,y=0,rad=5", "--hdg=10,20,0"])
    for line in lines:
        fields = dict(f.split("=") for f in line.split(","))
        assert abs(math.dist((float(fields["x"]), float(fields["y"])), (10, 20)) - 50) < 0.01
        # heading points at (10, 20): relative bearing 0
        x, y = float(fields["x"]), float(fields["y"])
        toward = math.degrees(math.atan2(10 - x, 20 - y)) % 360
        assert abs((float(fields["heading"]) - toward + 180) % 360 - 180) <= 0.5


def test_files_and_errors(tmp_path: Path) -> None:
    (tmp_path / "pos.txt").write_text("x=1,y=2\nx=3,y=4,hdg=90\nnot a position\n")
    lines, status = pickpos(["--amt=2", "--posfile=pos.txt"], cwd=str(tmp_path))
    assert status == 0 and sorted(lines) == ["x=1,y=2", "x=3,y=4,hdg=90"]
    assert pickpos(["--amt=3", "--posfile=pos.txt"], cwd=str(tmp_path)) == (
        ["Cannot pick 3 positions.", "File(s) only had 2 lines."], 1)
    assert pickpos(["--amt=2", "--vnames", "--file=out.txt"], cwd=str(tmp_path)) == ([], 0)
    assert (tmp_path / "out.txt").read_text() == "abe\nben\n"
    assert pickpos(["--nonsense"]) == (["Unhandled arg: --nonsense"], 1)
    assert pickpos(["--amt=0"]) == (["Unhandled arg: --amt=0"], 1)


def test_command_line(capsys: object) -> None:
    assert pickpos_command(["--amt=2", "--vnames"]) == 0
    assert pickpos_command(["--help"]) == 0

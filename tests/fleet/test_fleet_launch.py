"""`ivpc targ --from-launch`: the launch-script reader and the translation it writes.

The oracle for the translation is the script itself: each nsplug command the reader finds is run
through the nsplug library with exactly its arguments, and `ivpc targ` on the generated fleet must
write the same bytes.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from ivpc.commands.targ import run as targ
from ivpc.fleet.launch import parse_nsplug_args, translate
from ivpc.fleet.shell import NsplugCall, Unknown, run_script
from ivpc.grammar.nsplug import NsplugOptions, expand_file

VEHICLE_MOOS = "ServerPort = $(VPORT)\nCommunity = $(VNAME)\nMOOSTimeWarp = $(WARP)\nshare = $(SHARE_LISTEN)\n"
VEHICLE_BHV = "polygon = radial:: $(LOITER_POS), label=$(VNAME)\nstart = $(START_POS)\n"
SHORE_MOOS = "ServerPort = $(SPORT)\nMOOSTimeWarp = $(WARP)\nvehicles = $(VNAME1),$(VNAME2)\n"

# The Berta launch script of the manual's era (seed-platform.md §5.3), bug included: gilda's
# .bhv is built with START_POS1.
BERTA = """\
#!/bin/bash
WARP=1
JUST_BUILD="no"
for ARGI; do
    if [ "${ARGI}" = "--help" -o "${ARGI}" = "-h" ] ; then
        echo "launch.sh [WARP]"; exit 0
    elif [ "${ARGI}" = "--just_build" ] ; then
        JUST_BUILD="yes"
    else
        WARP=$ARGI
    fi
done

VNAME1="henry"; VPORT1="9201"
VNAME2="gilda"; VPORT2="9202"
SNAME="shoreside"; SPORT="9200"
START_POS1="0,0";  LOITER_POS1="x=0,y=-75"
START_POS2="80,0"; LOITER_POS2="x=125,y=-50"

nsplug meta_vehicle.moos targ_$VNAME1.moos -f WARP=$WARP VNAME1=$VNAME1 VNAME2=$VNAME2 \\
   VPORT1=$VPORT1 VPORT2=$VPORT2 VNAME=$VNAME1 VPORT=$VPORT1 SPORT=$SPORT SNAME=$SNAME \\
   START_POS=$START_POS1 SHARE_LISTEN=9301
nsplug meta_vehicle.moos targ_$VNAME2.moos -f WARP=$WARP VNAME1=$VNAME1 VNAME2=$VNAME2 \\
   VPORT1=$VPORT1 VPORT2=$VPORT2 VNAME=$VNAME2 VPORT=$VPORT2 SPORT=$SPORT SNAME=$SNAME \\
   START_POS=$START_POS2 SHARE_LISTEN=9302
nsplug meta_shoreside.moos targ_shoreside.moos -f WARP=$WARP VNAME1=$VNAME1 VNAME2=$VNAME2 \\
   VPORT1=$VPORT1 VPORT2=$VPORT2 SPORT=$SPORT SNAME=$SNAME
nsplug meta_vehicle.bhv targ_$VNAME1.bhv -f VNAME=$VNAME1 START_POS=$START_POS1 LOITER_POS=$LOITER_POS1
nsplug meta_vehicle.bhv targ_$VNAME2.bhv -f VNAME=$VNAME2 START_POS=$START_POS1 LOITER_POS=$LOITER_POS2

if [ ${JUST_BUILD} = "yes" ] ; then
    exit 0
fi
pAntler targ_henry.moos >& /dev/null &
sleep 1
pAntler targ_shoreside.moos >& /dev/null &
"""

# A fleet built in a loop, with a function, arithmetic ports and an unset environment variable.
LOOP = """\
#!/bin/bash
TIME_WARP=${WARP_OVERRIDE:-5}
NSFLAGS="--force"
COUNT=0
make_vehicle() {
    local NAME=$1
    PORT=$((9000 + COUNT + 1))
    nsplug meta_vehicle.moos targ_$NAME.moos $NSFLAGS WARP=$TIME_WARP VNAME=$NAME \\
        VPORT=$PORT SHARE_LISTEN=$((9300 + COUNT + 1)) XMODE=$XMODE
    nsplug meta_vehicle.bhv targ_$NAME.bhv $NSFLAGS VNAME=$NAME START_POS="$((COUNT * 20)),0" \\
        LOITER_POS="x=$((COUNT * 50)),y=-50"
    COUNT=$((COUNT + 1))
}
for V in abe ben cal; do
    make_vehicle $V
done
for ((i = 1; i <= 2; i++)); do
    nsplug meta_vehicle.bhv targ_extra$i.bhv -f VNAME=extra$i START_POS="$i,$i" LOITER_POS=x=1,y=1
done
"""


def _mission(folder: Path, script: str) -> Path:
    (folder / "meta_vehicle.moos").write_text(VEHICLE_MOOS)
    (folder / "meta_vehicle.bhv").write_text(VEHICLE_BHV)
    (folder / "meta_shoreside.moos").write_text(SHORE_MOOS)
    path = folder / "launch.sh"
    path.write_text(script)
    return path


def _script_outputs(script: Path) -> dict[str, bytes]:
    """What the script's own nsplug commands write (the oracle)."""
    outputs: dict[str, bytes] = {}
    for call in run_script(str(script)).calls:
        inv, why = parse_nsplug_args(call)
        assert inv is not None, why
        options = NsplugOptions(force=True, strict=inv.strict, lenient=inv.lenient, paths=tuple(inv.paths), cwd=call.cwd)
        outputs[inv.output] = expand_file(inv.template, inv.macros, options).output
    return outputs


@pytest.mark.parametrize("script", [BERTA, LOOP], ids=["berta", "loop"])
def test_fleet_from_launch_writes_what_the_script_writes(tmp_path: Path, script: str) -> None:
    launch = _mission(tmp_path, script)
    expected = _script_outputs(launch)
    assert targ(["--from-launch", str(launch)]) == 0
    assert targ([str(tmp_path / "fleet.toml")]) == 0
    for name, data in expected.items():
        assert (tmp_path / name).read_bytes() == data, name


def test_berta_translation_is_declarative(tmp_path: Path) -> None:
    translation = translate(str(_mission(tmp_path, BERTA)))
    assert translation.mismatches == []
    data = tomllib.loads(translation.toml)
    assert data["fleet"]["warp"] == 1
    assert [v["name"] for v in data["vehicles"]] == ["henry", "gilda"]
    assert data["ports"]["VPORT"] == {"start": 9201, "step": 1} or data["ports"]["VPORT"] == 9201
    assert data["shoreside"]["name"] == "shoreside"
    # the script's slip survives as an explicit, visible override on gilda's behavior file
    gilda = data["vehicles"][1]
    overrides = [t for t in gilda.get("templates", []) if isinstance(t, dict)]
    assert any(t["template"] == "meta_vehicle.bhv" and t["macros"]["START_POS"] == "0,0" for t in overrides)


def test_loop_translation_derives_names_and_ports(tmp_path: Path) -> None:
    data = tomllib.loads(translate(str(_mission(tmp_path, LOOP))).toml)
    assert [v["name"] for v in data["vehicles"]] == ["abe", "ben", "cal", "extra1", "extra2"]
    assert data["fleet"]["warp"] == 5


def test_shell_expansions(tmp_path: Path) -> None:
    script = tmp_path / "launch.sh"
    (tmp_path / "config.sh").write_text('FROM_CONFIG="yes"\n')
    script.write_text(
        'HERE=$(dirname $PWD)\nA=${UNSET:-dflt}\nB=${A:+set}\nC=$((7 / 2))\nD="x${A,,}y"\nsource ./config.sh\n'
        'E=${HERE##*/}\n[ "$A" = dflt ] && F=taken || F=not\nif [ -z "$UNSET" -a $C -eq 3 ]; then G=yes; else G=no; fi\n'
        "H='single $A'\n"
    )
    variables = run_script(str(script)).variables
    assert variables["A"] == "dflt" and variables["B"] == "set" and variables["C"] == "3"
    assert variables["D"] == "xdflty" and variables["FROM_CONFIG"] == "yes"
    assert variables["HERE"] == str(tmp_path.parent) and variables["E"] == tmp_path.parent.name
    assert variables["F"] == "taken" and variables["G"] == "yes" and variables["H"] == "single $A"


def test_what_cannot_be_translated_is_reported_line_by_line(tmp_path: Path) -> None:
    script = tmp_path / "launch.sh"
    script.write_text(
        "N=$(ls tmp | wc -l)\n"  # 1: F031
        "while true; do Y=1; done\n"  # 2: F032
        "if ping -c1 host; then Z=1; fi\n"  # 3: F033 (and ping itself: F034)
        "gen_obstacles > obs.txt\n"  # 4: F034
        "nsplug meta_vehicle.moos targ_a.moos -f VNAME=a NUM=$N\n"  # 5: F038
        "nsplug meta_vehicle.moos targ_b.moos -t VNAME=b\n"  # 6: F036
    )
    _mission(tmp_path, script.read_text())
    found = {(d.code, d.span.line) for d in translate(str(script)).diagnostics if d.span}
    for expected in [("F031", 1), ("F032", 2), ("F033", 3), ("F034", 4), ("F038", 5), ("F036", 6)]:
        assert expected in found, (expected, found)


def test_pinned_values_win_over_the_script(tmp_path: Path) -> None:
    script = _mission(tmp_path, "N=$(ls tmp | wc -l)\nN=$((N / 2))\nnsplug meta_vehicle.bhv targ_a.bhv -f VNAME=a START_POS=$N\n")
    translation = translate(str(script), {"N": "3"})
    assert not [d for d in translation.diagnostics if d.code in ("F031", "F038")]
    assert tomllib.loads(translation.toml)["vehicles"][0]["macros"]["START_POS"] == "3"


def test_nsplug_argument_rules() -> None:
    call = NsplugCall(
        file="launch.sh", line=1, cwd=".", text="",
        words=("in.moos", "out.moos", "-f", "--path=a: b", "-p", "DIR", "X= 1=2 ", "BARE", "-s", Unknown("n", "N=$(x)")),
    )
    inv, why = parse_nsplug_args(call)
    assert inv is not None, why
    assert (inv.template, inv.output, inv.strict) == ("in.moos", "out.moos", True)
    assert inv.paths == ["a", "b", "DIR"]
    assert inv.macros == {"DIR": "<defined>", "X": "1=2", "BARE": "<defined>", "N": ""}
    assert inv.unknown == {"N": "n"}
    assert parse_nsplug_args(NsplugCall(file="l", line=1, cwd=".", text="", words=("-f", "in", "out")))[0] is None


def test_from_launch_does_not_overwrite_an_existing_fleet_file(tmp_path: Path) -> None:
    launch = _mission(tmp_path, BERTA)
    (tmp_path / "fleet.toml").write_text("# mine\n")
    assert targ(["--from-launch", str(launch)]) == 2
    assert (tmp_path / "fleet.toml").read_text() == "# mine\n"
    assert targ(["--from-launch", str(launch), "-o", str(tmp_path / "other.toml")]) == 0
    assert tomllib.loads((tmp_path / "other.toml").read_text())["version"] == 1


def test_script_without_nsplug(tmp_path: Path) -> None:
    launch = _mission(tmp_path, "echo hello\n")
    assert targ(["--from-launch", str(launch)]) == 1
    assert not (tmp_path / "fleet.toml").exists()


def test_sourced_file_missing_env_variable_and_duplicate_output(tmp_path: Path) -> None:
    script = _mission(
        tmp_path,
        "source ./nope.sh\n"  # 1: F030
        "nsplug meta_vehicle.bhv targ_a.bhv -f VNAME=a START_POS=$FROM_ENV LOITER_POS=1\n"  # 2: F035
        "nsplug meta_vehicle.bhv targ_a.bhv -f VNAME=b START_POS=0 LOITER_POS=1\n",  # 3: F039
    )
    translation = translate(str(script))
    found = {(d.code, d.span.line) for d in translation.diagnostics if d.span}
    assert {("F030", 1), ("F035", 2), ("F039", 3)} <= found, found
    (tmp_path / "fleet.toml").write_text(translation.toml)
    assert targ([str(tmp_path / "fleet.toml")]) == 0
    # the last command writing targ_a.bhv wins, as in the script
    assert "label=b" in (tmp_path / "targ_a.bhv").read_text()


def test_fleet_file_written_elsewhere_still_builds_in_the_mission_folder(tmp_path: Path) -> None:
    mission = tmp_path / "mission"
    mission.mkdir()
    launch = _mission(mission, BERTA)
    (mission / "plug_extra.moos").write_text("extra = $(VNAME)\n")
    (mission / "meta_vehicle.moos").write_text(VEHICLE_MOOS + "#include plug_extra.moos\n")
    expected = _script_outputs(launch)
    elsewhere = tmp_path / "config" / "fleet.toml"
    elsewhere.parent.mkdir()
    assert targ(["--from-launch", str(launch), "-o", str(elsewhere)]) == 0
    assert tomllib.loads(elsewhere.read_text())["fleet"]["directory"] == "../mission"
    assert targ([str(elsewhere)]) == 0
    for name, data in expected.items():
        assert (mission / name).read_bytes() == data, name


def test_case_statements_are_evaluated(tmp_path: Path) -> None:
    script = _mission(
        tmp_path,
        "VROLE=chaser\n"
        "case $VROLE in\n"
        "  evader) SPD=1 ;;\n"
        "  chase*|hunter) SPD=2 ;;\n"
        "  *) SPD=3 ;;\n"
        "esac\n"
        "for ARGI; do\n"
        "  case $ARGI in --help|-h) exit 0 ;; esac\n"
        "done\n"
        "nsplug meta_vehicle.bhv targ_a.bhv -f VNAME=a START_POS=$SPD\n",
    )
    translation = translate(str(script))
    assert not [d for d in translation.diagnostics if d.code in ("F032", "F033")]
    assert tomllib.loads(translation.toml)["vehicles"][0]["macros"]["START_POS"] == "2"


def test_undecidable_case_statement_is_reported(tmp_path: Path) -> None:
    script = _mission(
        tmp_path,
        "case $(hostname) in\n  boat*) SPD=2 ;;\nesac\nnsplug meta_vehicle.bhv targ_a.bhv -f VNAME=a START_POS=1\n",
    )
    assert ("F033", 1) in {(d.code, d.span.line) for d in translate(str(script)).diagnostics if d.span}


def test_while_loops_are_evaluated_and_undecidable_ones_reported(tmp_path: Path) -> None:
    script = _mission(
        tmp_path,
        "I=1\n"
        "while [ $I -le 2 ]; do\n"
        "  nsplug meta_vehicle.bhv targ_v$I.bhv -f VNAME=v$I START_POS=$I\n"
        "  I=$((I+1))\n"
        "done\n"
        "while read -r LINE; do nsplug meta_vehicle.bhv targ_x.bhv -f VNAME=x; done\n",
    )
    translation = translate(str(script))
    names = [v["name"] for v in tomllib.loads(translation.toml)["vehicles"]]
    assert names == ["v1", "v2"]
    assert ("F033", 6) in {(d.code, d.span.line) for d in translation.diagnostics if d.span}

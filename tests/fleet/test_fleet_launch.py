"""`ivpc targ --from-launch`: the script is traced under bash and the fleet file made from the trace.

The oracle is bash itself: the script is also run plainly (in another copy, with `nsplug` on PATH
being `ivpc nsplug` and `pickpos` being `ivpc pickpos`), and `ivpc targ` on the generated fleet
must write the same bytes it wrote.
"""

from __future__ import annotations

import functools
import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from ivpc.commands.nsplug import run as nsplug
from ivpc.commands.targ import run as targ
from ivpc.fleet.launch import parse_nsplug_args
from ivpc.fleet.launch import translate as _translate
from ivpc.fleet.trace import Call, namespaces_available, script_options
from ivpc.fleet.trace import trace_script as _trace_script

pytestmark = pytest.mark.skipif(shutil.which("bash") is None, reason="the trace runs launch scripts under bash")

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
uMAC targ_shoreside.moos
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

# `ivpc nsplug` in this process for the trace's nsplug stand-in, as the commands pass it
translate = functools.partial(_translate, nsplug=nsplug)
trace_script = functools.partial(_trace_script, nsplug=nsplug)



def _mission(folder: Path, script: str, name: str = "launch.sh") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "meta_vehicle.moos").write_text(VEHICLE_MOOS)
    (folder / "meta_vehicle.bhv").write_text(VEHICLE_BHV)
    (folder / "meta_shoreside.moos").write_text(SHORE_MOOS)
    path = folder / name
    path.write_text(script)
    path.chmod(0o755)
    return path


def _bash_outputs(mission: Path, script: str, args: list[str], tmp_path: Path) -> dict[str, bytes]:
    """The oracle: the script run plainly by bash in a copy; each nsplug it runs is then expanded
    by `ivpc nsplug` with exactly its arguments, in its folder, in order (pickpos is ivpc's)."""
    copy = tmp_path / "oracle"
    shutil.copytree(mission, copy)
    tools = tmp_path / "oracle-bin"
    tools.mkdir()
    log = tmp_path / "oracle-nsplug.log"
    for name, body in (("nsplug", f'printf "%s\\0" "$PWD" "$#" "$@" >> {log}'),
                       ("pickpos", f'exec "{sys.executable}" -m ivpc pickpos "$@"'),
                       ("pAntler", "exit 0"), ("uMAC", "exit 0"), ("sleep", "exit 0")):
        (tools / name).write_text(f"#!/bin/bash\n{body}\n")
        (tools / name).chmod(0o755)
    env = {"PATH": f"{tools}:/usr/bin:/bin", "HOME": str(tmp_path)}
    done = subprocess.run(["bash", script, *args], cwd=copy, env=env, capture_output=True, timeout=120,
                          stdin=subprocess.DEVNULL)
    assert done.returncode == 0, done.stderr
    fields = log.read_bytes().decode().split("\0")[:-1] if log.exists() else []
    here = os.getcwd()
    try:
        while fields:
            cwd, count = fields[0], int(fields[1])
            argv, fields = fields[2:2 + count], fields[2 + count:]
            os.chdir(cwd)
            nsplug(argv)
    finally:
        os.chdir(here)
    return {p.name: p.read_bytes() for p in copy.glob("targ_*")}


def _regenerated(mission: Path) -> dict[str, bytes]:
    for old in mission.glob("targ_*"):
        old.unlink()
    assert targ([str(mission / "fleet.toml")]) == 0
    return {p.name: p.read_bytes() for p in mission.glob("targ_*")}


def _translate_and_compare(mission: Path, script: Path, tmp_path: Path, args: list[str] | None = None) -> dict:
    """Trace + translate, then `ivpc targ` must write exactly what bash's own run wrote."""
    expected = _bash_outputs(mission, script.name, args or [], tmp_path)
    assert targ(["--from-launch", str(script), "--", *(args or [])]) == 0
    assert _regenerated(mission) == expected
    assert expected
    return tomllib.loads((mission / "fleet.toml").read_text())


@pytest.mark.parametrize("script", [BERTA, LOOP], ids=["berta", "loop"])
def test_fleet_from_launch_writes_what_the_script_writes(tmp_path: Path, script: str) -> None:
    mission = tmp_path / "m"
    _translate_and_compare(mission, _mission(mission, script), tmp_path, ["--just_build"] if script is BERTA else [])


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


def test_child_scripts_run_with_their_arguments(tmp_path: Path) -> None:
    mission = tmp_path / "m"
    _mission(mission, "", "unused.sh")
    (mission / "launch_vehicle.sh").write_text(
        "#!/bin/bash\nVNAME=abe; PORT=9001\nfor ARGI; do\n"
        '  case "$ARGI" in --vname=*) VNAME="${ARGI#--vname=}" ;; --mport=*) PORT="${ARGI#--mport=}" ;; esac\ndone\n'
        "nsplug meta_vehicle.moos targ_$VNAME.moos -f VNAME=$VNAME VPORT=$PORT WARP=1 SHARE_LISTEN=$((PORT + 300))\n"
        "nsplug meta_vehicle.bhv targ_$VNAME.bhv -f VNAME=$VNAME START_POS=0,0 LOITER_POS=x=0,y=0\n"
    )
    (mission / "launch_vehicle.sh").chmod(0o755)
    script = _mission(
        mission,
        "#!/bin/bash -e\n./launch_vehicle.sh --vname=abe --mport=9001\nbash launch_vehicle.sh --vname=ben --mport=9002\n"
        "nsplug meta_shoreside.moos targ_shoreside.moos -f SPORT=9000 WARP=1 VNAME1=abe VNAME2=ben\n",
    )
    data = _translate_and_compare(mission, script, tmp_path)
    assert [v["name"] for v in data["vehicles"]] == ["abe", "ben"]
    assert data["ports"]["VPORT"] == 9001


def test_seq_arrays_and_read_loops(tmp_path: Path) -> None:
    mission = tmp_path / "m"
    (mission).mkdir()
    (mission / "positions.txt").write_text("abe 0,0\nben 40,-10\ncal 80,-20\n")
    script = _mission(
        mission,
        "#!/bin/bash\nVAMT=3\nNAMES=(`pickpos --amt=$VAMT --vnames`)\n"
        "for IX in `seq 1 $VAMT`; do\n  N=${NAMES[$((IX-1))]}\n"
        "  nsplug meta_vehicle.moos targ_$N.moos -f VNAME=$N VPORT=900$IX WARP=1 SHARE_LISTEN=930$IX\ndone\n"
        "while read -r NAME POS; do\n"
        "  nsplug meta_vehicle.bhv targ_$NAME.bhv -f VNAME=$NAME START_POS=$POS LOITER_POS=x=1,y=2\n"
        "done < positions.txt\n",
    )
    data = _translate_and_compare(mission, script, tmp_path)
    assert [v["name"] for v in data["vehicles"]] == ["abe", "ben", "cal"]
    # the names came from the pickpos stand-in: the fleet file says so next to nothing else but the header
    assert "pickpos" in (mission / "fleet.toml").read_text()


def test_arithmetic(tmp_path: Path) -> None:
    mission = tmp_path / "m"
    script = _mission(
        mission,
        "#!/bin/bash\nx_number=130\nfor IX in 1 2; do\n"
        "  X=$((x_number-100 + IX*20)); Y=$(( (IX % 2) ? -5 : 5 ))\n"
        "  nsplug meta_vehicle.bhv targ_v$IX.bhv -f VNAME=v$IX START_POS=$X,$Y LOITER_POS=x=$((X/2)),y=$((Y*3))\n"
        "done\n",
    )
    data = _translate_and_compare(mission, script, tmp_path)
    assert [v["macros"]["START_POS"] for v in data["vehicles"]] == ["50,-5", "70,5"]


def test_nsplug_xfile_option_is_kept(tmp_path: Path) -> None:
    mission = tmp_path / "m"
    script = _mission(mission, "#!/bin/bash\nnsplug meta_vehicle.moos targ_a.moos -f -x VNAME=a VPORT=1 WARP=1 SHARE_LISTEN=2\n")
    (mission / "meta_vehicle.moosx").write_text("from the x file = $(VNAME)\n")
    data = _translate_and_compare(mission, script, tmp_path)
    assert data["nsplug"]["xfile"] is True
    assert (mission / "targ_a.moos").read_text().startswith("from the x file = a\n")


def test_nsplug_flags_built_in_an_array(tmp_path: Path) -> None:
    mission = tmp_path / "m"
    script = _mission(
        mission,
        '#!/bin/bash\nNSFLAGS=(--strict --force "--path=plugs")\n[ "$1" = "-i" ] && NSFLAGS+=(--interactive)\n'
        'nsplug meta_vehicle.moos targ_a.moos "${NSFLAGS[@]}" VNAME=a VPORT=1 WARP=1 SHARE_LISTEN=2\n',
    )
    (mission / "plugs").mkdir()
    data = _translate_and_compare(mission, script, tmp_path)
    assert data["nsplug"]["strict"] is True and data["nsplug"]["paths"] == ["plugs"]
    assert "interactive" not in data["nsplug"]


def test_script_arguments_after_dashdash(tmp_path: Path) -> None:
    mission = tmp_path / "m"
    script = _mission(
        mission,
        '#!/bin/bash\nAMT=1; WARP=1\nfor ARGI; do\n  if [ "${ARGI:0:6}" = "--amt=" ]; then AMT=${ARGI#--amt=}\n'
        '  elif [ "${ARGI//[^0-9]/}" = "$ARGI" ]; then WARP=$ARGI; fi\ndone\n'
        "for N in $(pickpos --amt=$AMT --vnames); do\n"
        "  nsplug meta_vehicle.bhv targ_$N.bhv -f VNAME=$N START_POS=0,0 LOITER_POS=x=0,y=0 WARP=$WARP\ndone\n",
    )
    data = _translate_and_compare(mission, script, tmp_path, ["--amt=3", "10"])
    assert [v["name"] for v in data["vehicles"]] == ["abe", "ben", "cal"]
    assert data["fleet"]["warp"] == 10
    assert "--amt=" in script_options(script.read_text())


def test_script_without_just_make_launches_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    mission = tmp_path / "m"
    script = _mission(mission, BERTA.replace('"--just_build"', '"--only_this"'))
    # a real pAntler on the user's PATH would leave a mark; the trace's PATH never reaches it
    real = tmp_path / "moos-bin"
    real.mkdir()
    marker = tmp_path / "pAntler-ran"
    (real / "pAntler").write_text(f"#!/bin/bash\ntouch {marker}\n")
    (real / "pAntler").chmod(0o755)
    monkeypatch.setenv("PATH", f"{real}:{os.environ['PATH']}")
    translation = translate(str(script))
    assert translation.fleet is not None and translation.mismatches == []
    assert not marker.exists()
    trace = translation.trace
    assert trace is not None and trace.just_make == ""
    # (background jobs record in the order they happen to run)
    assert sorted(c.command() for c in trace.launches()) == [
        "pAntler targ_henry.moos", "pAntler targ_shoreside.moos", "uMAC targ_shoreside.moos"
    ]
    launches = [d for d in translation.diagnostics if d.code == "F043"]
    assert launches and "pAntler targ_henry.moos" in launches[0].message
    assert "It would have started: " in translation.toml and "pAntler targ_henry.moos" in translation.toml


def test_a_script_that_hangs_is_stopped(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    marker = f"ivpc-hang-marker-{os.getpid()}"
    script = _mission(
        tmp_path / "m",
        "#!/bin/bash\nnsplug meta_vehicle.bhv targ_a.bhv -f VNAME=a START_POS=1 LOITER_POS=2\n"
        f"bash -c 'exec -a {marker} /bin/sleep 300' &\nwhile true; do :; done\n",
    )
    assert targ(["--from-launch", str(script), "--time-limit", "1.5"]) == 1
    err = capsys.readouterr().err
    assert "F040" in err and "time limit" in err
    # what it started in the background is gone with it
    alive = []
    for proc in Path("/proc").iterdir():
        try:
            if marker in (proc / "cmdline").read_bytes().decode(errors="replace"):
                alive.append(proc.name)
        except OSError:
            continue
    assert alive == []
    # what it did before the limit is translated
    assert tomllib.loads((tmp_path / "m" / "fleet.toml").read_text())["vehicles"][0]["name"] == "a"


DELETER = """\
#!/bin/bash
nsplug meta_vehicle.bhv targ_a.bhv -f VNAME=a START_POS=1 LOITER_POS=2
cd .. && rm -rf ./*
rm -f "$1"
echo mine > "$HOME/.bashrc"
"""


@pytest.mark.skipif(not namespaces_available(), reason="needs unprivileged user namespaces (else best-effort, below)")
def test_a_script_cannot_touch_the_users_folder(tmp_path: Path) -> None:
    mission = tmp_path / "m"
    script = _mission(mission, DELETER)
    victim = mission / "meta_vehicle.moos"
    beside = tmp_path / "beside.txt"
    beside.write_text("keep\n")
    translation = translate(str(script), [str(victim)])
    assert victim.exists() and beside.exists() and script.exists()
    assert not (mission / "targ_a.bhv").exists()  # nor does the trace write its targ files there
    assert translation.fleet is not None
    outside = [d for d in translation.diagnostics if d.code == "F041"]
    assert outside and "blocked" in outside[0].message


def test_without_namespaces_a_write_outside_is_detected(tmp_path: Path) -> None:
    mission = tmp_path / "m"
    script = _mission(mission, DELETER)
    victim = mission / "meta_vehicle.moos"
    (tmp_path / "beside.txt").write_text("keep\n")
    trace = trace_script(str(script), [str(victim)], isolate=False)
    assert not trace.isolated
    assert str(victim) in trace.outside  # best-effort: it happened, and it is reported
    assert (tmp_path / "beside.txt").exists()  # `cd .. && rm -rf ./*` stayed in the copy
    assert script.exists()
    translation = translate(str(script), trace=trace)
    assert any(d.code == "F041" and "detected" in d.message for d in translation.diagnostics)


@pytest.mark.skipif(not namespaces_available(), reason="needs unprivileged user namespaces")
def test_with_namespaces_there_is_no_network_and_nothing_outside_is_writable(tmp_path: Path) -> None:
    script = _mission(
        tmp_path / "m",
        "#!/bin/bash\n(exec 3<>/dev/tcp/127.0.0.1/9) 2>/dev/null && echo NET-OPEN || echo NET-CLOSED\n"
        f"touch {tmp_path}/escaped 2>/dev/null || echo WRITE-BLOCKED\n"
        "nsplug meta_vehicle.bhv targ_a.bhv -f VNAME=a START_POS=1 LOITER_POS=2\n",
    )
    trace = trace_script(str(script))
    assert "NET-CLOSED" in trace.stdout and "WRITE-BLOCKED" in trace.stdout
    assert not (tmp_path / "escaped").exists()


def test_a_script_that_asks_for_input_gets_none(tmp_path: Path) -> None:
    script = _mission(
        tmp_path / "m",
        '#!/bin/bash\necho -n "Hit any key to continue"\nread ANSWER\n'
        'while read -r LINE; do N=$LINE; done < meta_vehicle.bhv\n'  # reading a file is not asking
        'nsplug meta_vehicle.bhv targ_a.bhv -f VNAME=a START_POS="[$ANSWER]" LOITER_POS=2\n',
    )
    translation = translate(str(script))
    asked = [d for d in translation.diagnostics if d.code == "F042"]
    assert [(d.span.file, d.span.line) for d in asked if d.span] == [("launch.sh", 3)]
    assert tomllib.loads(translation.toml)["vehicles"][0]["macros"]["START_POS"] == "[]"


def test_failures_and_unknown_commands_are_reported(tmp_path: Path) -> None:
    script = _mission(
        tmp_path / "m",
        "#!/bin/bash\nVNAME=`get_heron_info.sh --name`\n"
        "nsplug meta_vehicle.moos -t VNAME=b\n"
        "nsplug meta_vehicle.bhv targ_a.bhv -f VNAME=a START_POS=1 LOITER_POS=2\n"
        "nsplug meta_vehicle.bhv targ_a.bhv -f VNAME=b START_POS=1 LOITER_POS=2\nexit 3\n",
    )
    translation = translate(str(script))
    found = {(d.code, d.span.line if d.span else 0) for d in translation.diagnostics}
    assert {("F045", 2), ("F036", 3), ("F039", 5), ("F044", 1)} <= found, found
    (tmp_path / "m" / "fleet.toml").write_text(translation.toml)
    assert targ([str(tmp_path / "m" / "fleet.toml")]) == 0
    assert "label=b" in (tmp_path / "m" / "targ_a.bhv").read_text()  # the last run wins, as in the script


def test_a_helper_script_in_the_mission_folder_runs(tmp_path: Path) -> None:
    mission = tmp_path / "m"
    script = _mission(mission, "#!/bin/bash\nnsplug meta_vehicle.bhv targ_a.bhv -f VNAME=`get_heron_info.sh --name` START_POS=1 LOITER_POS=2\n")
    (mission / "get_heron_info.sh").write_text("#!/bin/bash\necho heron7\n")
    data = tomllib.loads(translate(str(script)).toml)
    assert data["vehicles"][0]["macros"]["VNAME"] == "heron7"


def test_nsplug_argument_rules() -> None:
    call = Call(program="nsplug", cwd=".", kind="nsplug",
                argv=["in.moos", "out.moos", "-f", "-x", "--path=a: b", "-p", "DIR", "X= 1=2 ", "BARE", "-s", "-I"])
    inv, why = parse_nsplug_args(call)
    assert inv is not None, why
    assert (inv.template, inv.output, inv.strict, inv.xfile, inv.impatient) == ("in.moos", "out.moos", True, True, True)
    assert inv.paths == ["a", "b", "DIR"]
    assert inv.macros == {"DIR": "<defined>", "X": "1=2", "BARE": "<defined>"}
    assert parse_nsplug_args(Call(program="nsplug", cwd=".", kind="nsplug", argv=["-f", "in", "out"]))[0] is None


def test_from_launch_does_not_overwrite_an_existing_fleet_file(tmp_path: Path) -> None:
    launch = _mission(tmp_path, BERTA)
    (tmp_path / "fleet.toml").write_text("# mine\n")
    assert targ(["--from-launch", str(launch)]) == 2
    assert (tmp_path / "fleet.toml").read_text() == "# mine\n"
    assert targ(["--from-launch", str(launch), "-o", str(tmp_path / "other.toml")]) == 0
    assert tomllib.loads((tmp_path / "other.toml").read_text())["version"] == 1


def test_script_without_nsplug(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    launch = _mission(tmp_path, "echo hello\n")
    assert targ(["--from-launch", str(launch)]) == 1
    assert "F037" in capsys.readouterr().err
    assert not (tmp_path / "fleet.toml").exists()


def test_fleet_file_written_elsewhere_still_builds_in_the_mission_folder(tmp_path: Path) -> None:
    mission = tmp_path / "mission"
    launch = _mission(mission, BERTA)
    (mission / "plug_extra.moos").write_text("extra = $(VNAME)\n")
    (mission / "meta_vehicle.moos").write_text(VEHICLE_MOOS + "#include plug_extra.moos\n")
    expected = _bash_outputs(mission, "launch.sh", ["--just_build"], tmp_path)
    elsewhere = tmp_path / "config" / "fleet.toml"
    elsewhere.parent.mkdir()
    assert targ(["--from-launch", str(launch), "-o", str(elsewhere)]) == 0
    assert tomllib.loads(elsewhere.read_text())["fleet"]["directory"] == "../mission"
    assert targ([str(elsewhere)]) == 0
    for name, data in expected.items():
        assert (mission / name).read_bytes() == data, name


MIRROR = Path("/work/.mirror/moos-ivp+moos-ivp/repo")


@pytest.mark.skipif(not MIRROR.is_dir() or shutil.which("git") is None, reason="needs today's MOOS-IvP source (git mirror)")
def test_todays_m2_berta_translates(tmp_path: Path) -> None:
    archive = subprocess.run(["git", "-C", str(MIRROR), "archive", "HEAD", "ivp/missions/m2_berta"], capture_output=True)
    assert archive.returncode == 0
    subprocess.run(["tar", "-x", "-C", str(tmp_path)], input=archive.stdout, check=True)
    mission = tmp_path / "ivp" / "missions" / "m2_berta"
    data = _translate_and_compare(mission, mission / "launch.sh", tmp_path, ["--just_make"])
    assert [v["name"] for v in data["vehicles"]] == ["abe", "ben"]
    assert data["shoreside"]["macros"]["VNAMES"] == "abe:ben"

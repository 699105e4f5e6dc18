"""The behavior plugin interface (docs/plugins.md) with the example plugin of tests/plugins/.

The plugin is made known the way an installed package is, by its distribution metadata on
`sys.path` (a `<name>.dist-info` folder with the entry points of its pyproject.toml): the
"Without installing" way of docs/plugins.md, so the test changes no environment.
"""

from __future__ import annotations

import shutil
import sys
import tomllib
from collections.abc import Iterator
from pathlib import Path

import pytest

from ivpc.checker.engine import CheckOptions, check_paths, clear_load_cache
from ivpc.cli import main
from ivpc.diagnostics import Diagnostic, Severity
from ivpc.runtime.helm_script import helm_from_bhv_text, parse_script, run_helm
from ivpc.schemas import plugins

EXAMPLE = Path(__file__).resolve().parent / "plugins" / "ivpc_pulse_plugin"

MOOS = """ServerHost   = localhost
ServerPort   = 9000
Community    = alpha
MOOSTimeWarp = 1

// Forest Lake, Maine: the datum of every example mission in the manual
LatOrigin    = 43.825300
LongOrigin   = -70.330400

//------------------------------------------
// Antler configuration block (Listing 6, plus pLogger)
ProcessConfig = ANTLER
{
  MSBetweenLaunches = 200

  Run = MOOSDB          @ NewConsole = false
  Run = uSimMarine      @ NewConsole = false
  Run = pNodeReporter   @ NewConsole = false
  Run = pMarinePID      @ NewConsole = false
  Run = pMarineViewer   @ NewConsole = false
  Run = pHelmIvP        @ NewConsole = false
  Run = pLogger         @ NewConsole = false
}

//------------------------------------------
// uSimMarine configuration block (Listing 7)
ProcessConfig = uSimMarine
{
  AppTick       = 10
  CommsTick     = 10

  START_X       = 0
  START_Y       = 0
  START_SPEED   = 0
  START_HEADING = 180
  PREFIX        = NAV
}

//------------------------------------------
// pHelmIvP configuration block
ProcessConfig = pHelmIvP
{
  AppTick    = 4
  CommsTick  = 4

  Behaviors  = pulse.bhv
  Domain     = course:0:359:360
  Domain     = speed:0:4:21
}

//------------------------------------------
// pMarinePID configuration block
ProcessConfig = pMarinePID
{
  AppTick    = 20
  CommsTick  = 20

  VERBOSE       = true
  DEPTH_CONTROL = false

  // Yaw PID controller
  YAW_PID_KP             = 1.2
  YAW_PID_KD             = 0.0
  YAW_PID_KI             = 0.3
  YAW_PID_INTEGRAL_LIMIT = 0.07

  // Speed PID controller
  SPEED_PID_KP             = 1.0
  SPEED_PID_KD             = 0.0
  SPEED_PID_KI             = 0.0
  SPEED_PID_INTEGRAL_LIMIT = 0.07

  // Maximums
  MAXRUDDER  = 100
  MAXTHRUST  = 100

  // A non-zero SPEED_FACTOR overrides the speed PID:
  // DESIRED_THRUST = DESIRED_SPEED * SPEED_FACTOR
  SPEED_FACTOR = 20
}

//------------------------------------------
// pNodeReporter configuration block
ProcessConfig = pNodeReporter
{
  AppTick    = 2
  CommsTick  = 2

  PLATFORM_TYPE   = KAYAK
  PLATFORM_LENGTH = 4
}

//------------------------------------------
// pMarineViewer configuration block
ProcessConfig = pMarineViewer
{
  AppTick    = 4
  CommsTick  = 4

  TIFF_FILE     = forrest19.tif
  set_pan_x     = -90
  set_pan_y     = -280
  zoom          = 0.65
  hash_delta    = 50
  hash_shade    = 0.22
  hash_viewable = true

  scope  = WPT_STAT
  scope  = VIEW_SEGLIST
  scope  = VIEW_POINT

  // The command-and-control variables of alpha.bhv. Several BUTTON_ONE
  // lines add their postings to the same button.
  BUTTON_ONE = DEPLOY # DEPLOY=true
  BUTTON_ONE = MOOS_MANUAL_OVERRIDE=false # RETURN=false
  BUTTON_TWO = RETURN # RETURN=true
}

//------------------------------------------
// pLogger configuration block
ProcessConfig = pLogger
{
  AppTick   = 8
  CommsTick = 8

  File            = LOG_ALPHA
  PATH            = ./
  AsyncLog        = true
  FileTimeStamp   = true
  LogAuxSrc       = true
  WildCardLogging = true
  WildCardOmitPattern = *_STATUS
}
"""

BHV = """initialize DEPLOY = false
Behavior = BHV_Pulse
{
  name      = pulse
  condition = DEPLOY = true
  speed     = {speed}
  heading   = 90
  period    = 10
  pulses    = 2
  endflag   = DEPLOY = false
}
"""


def _dist_info(target: Path) -> None:
    """The example's package and its metadata, as `pip install` would lay them out."""
    project = tomllib.loads((EXAMPLE / "pyproject.toml").read_text())["project"]
    shutil.copytree(EXAMPLE / "ivpc_pulse", target / "ivpc_pulse")
    info = target / f"{project['name'].replace('-', '_')}-{project['version']}.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {project['name']}\nVersion: {project['version']}\n")
    lines = []
    for group, points in project["entry-points"].items():
        lines.append(f"[{group}]")
        lines += [f"{name} = {value}" for name, value in points.items()]
    (info / "entry_points.txt").write_text("\n".join(lines) + "\n")


@pytest.fixture
def on_path() -> Iterator[list[Path]]:
    """Folders put at the front of sys.path for the test (the plugins are found again after)."""
    added: list[Path] = []
    plugins.reset()
    yield added
    for folder in added:
        sys.path.remove(str(folder))
    for name in [m for m in sys.modules if m.split(".")[0] in ("ivpc_pulse", "ivpc_broken")]:
        del sys.modules[name]
    plugins.reset()
    clear_load_cache()


@pytest.fixture
def pulse_installed(tmp_path: Path, on_path: list[Path]) -> Path:
    site = tmp_path / "site"
    site.mkdir()
    _dist_info(site)
    sys.path.insert(0, str(site))
    on_path.append(site)
    plugins.reset()
    return site


def _mission(tmp_path: Path, speed: str = "2") -> Path:
    folder = tmp_path / "mission"
    folder.mkdir(parents=True)
    (folder / "pulse.moos").write_text(MOOS)
    (folder / "pulse.bhv").write_text(BHV.replace("{speed}", speed))
    return folder / "pulse.moos"


def _check(path: Path) -> list[Diagnostic]:
    clear_load_cache()
    return list(check_paths([str(path)], CheckOptions()).diagnostics)


def _errors(diags: list[Diagnostic]) -> list[Diagnostic]:
    return [d for d in diags if d.severity is Severity.ERROR]


def test_without_the_plugin_the_type_is_one_diagnostic_naming_the_interface(tmp_path: Path, on_path: list[Path]) -> None:
    diags = [d for d in _check(_mission(tmp_path)) if d.code in ("S004", "R001")]
    assert len(diags) == 1
    assert "plugin" in diags[0].message and "docs/plugins.md" in diags[0].message


def test_ivpc_run_refuses_an_unknown_type_with_one_error(tmp_path: Path, on_path: list[Path],
                                                         capsys: pytest.CaptureFixture[str]) -> None:
    moos = _mission(tmp_path)
    bhv = moos.parent / "pulse.bhv"
    bhv.write_text(bhv.read_text().replace("BHV_Pulse", "BHV_Qzxw"))  # close to no known type: S004 is a warning
    code = main(["run", str(moos), "--out", str(tmp_path / "out"), "--no-plot", "--limit", "10"])
    err = capsys.readouterr().err
    assert code == 1
    about = [line for line in err.splitlines() if "BHV_Qzxw" in line and ": error:" in line or ": warning:" in line
             and "BHV_Qzxw" in line]
    assert len(about) == 1 and "[R001]" in about[0] and "ivpc.behaviors" in about[0]


def test_with_the_plugin_check_judges_its_parameters(tmp_path: Path, pulse_installed: Path) -> None:
    assert _errors(_check(_mission(tmp_path))) == []
    bad = _errors(_check(_mission(tmp_path / "bad", speed="-1")))
    assert [d.code for d in bad] == ["S014"] and "speed" in bad[0].message
    assert bad[0].span is not None and bad[0].span.line == 6


def test_with_the_plugin_the_helm_runs_the_behavior(pulse_installed: Path) -> None:
    helm, diags = helm_from_bhv_text(BHV.replace("{speed}", "2").replace("initialize DEPLOY = false",
                                                                              "initialize DEPLOY = true"))
    assert not _errors(diags)
    script, _ = parse_script([{"t": 0, "nav": {"x": 0, "y": 0, "heading": 90, "speed": 0}},
                              {"t": 0, "var": "MOOS_MANUAL_OVERIDE", "value": "false"}])
    assert script is not None
    result = run_helm(helm, script, 45.0)
    states = [m.value for m in result.messages if m.var == "PULSE_STATE"]
    speeds = [m.value for m in result.messages if m.var == "DESIRED_SPEED"]
    assert states == ["on", "off", "on", "off"]
    assert 2.0 in speeds and 0.0 in speeds
    assert "false" in [m.value for m in result.messages if m.var == "DEPLOY"]  # the endflag after two pulses


def test_ivpc_run_runs_a_mission_with_the_plugin(tmp_path: Path, pulse_installed: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    moos = _mission(tmp_path)
    code = main(["run", str(moos), "--out", str(tmp_path / "out"), "--no-plot", "-q", "--limit", "120"])
    assert code == 0, capsys.readouterr()
    track = (tmp_path / "out" / "alpha.csv").read_text().splitlines()
    xs = [float(row.split(",")[1]) for row in track[1:]]
    assert max(xs) > 15  # it went east at 2 m/s for two 10 s pulses


def test_a_broken_plugin_is_an_error_where_its_type_is_used(tmp_path: Path, on_path: list[Path]) -> None:
    site = tmp_path / "site"
    info = site / "ivpc_broken-0.1.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: ivpc-broken\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[ivpc.behaviors]\nBHV_Pulse = ivpc_broken_missing:PLUGIN\n"
                                           "BHV_Waypoint = ivpc_broken_missing:PLUGIN\n")
    sys.path.insert(0, str(site))
    on_path.append(site)
    plugins.reset()
    diags = _errors(_check(_mission(tmp_path)))
    assert [d.code for d in diags] == ["S007"]
    assert "failed to load" in diags[0].message and "ModuleNotFoundError" in diags[0].message
    found = plugins.plugins()
    assert "built-in" in found.problems["BHV_Waypoint"]  # a plugin never replaces a built-in behavior

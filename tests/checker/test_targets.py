from __future__ import annotations

from pathlib import Path

from ivpc.checker.targets import collect_targets


def test_folder_skips_plug_fragments_generated_targs_and_helm_behavior_files(tmp_path: Path) -> None:
    (tmp_path / "meta_vehicle.moos").write_text("#include plug_uSimMarine.moos\nProcessConfig = pHelmIvP\n{\n  behaviors = targ_$(VNAME).bhv\n}\n")
    (tmp_path / "plug_uSimMarine.moos").write_text("ProcessConfig = uSimMarine\n{\n}\n")
    (tmp_path / "meta_vehicle.bhv").write_text("initialize DEPLOY = false\n")
    (tmp_path / "targ_henry.moos").write_text("// generated\n")
    (tmp_path / "alpha.moos").write_text("ProcessConfig = pHelmIvP\n{\n  behaviors = alpha.bhv  // the helm's\n}\n")
    (tmp_path / "alpha.bhv").write_text("initialize DEPLOY = false\n")
    (tmp_path / "loose.bhv").write_text("initialize X = 1\n")
    hidden = tmp_path / ".git"
    hidden.mkdir()
    (hidden / "x.moos").write_text("")
    names = sorted(p.name for p in collect_targets([str(tmp_path)]))
    assert names == ["alpha.moos", "loose.bhv", "meta_vehicle.moos"]


def test_named_files_are_always_targets(tmp_path: Path) -> None:
    plug = tmp_path / "plug_a.moos"
    plug.write_text("x = 1\n")
    (tmp_path / "m.moos").write_text("#include plug_a.moos\n")
    assert collect_targets([str(plug), str(plug)]) == [plug]

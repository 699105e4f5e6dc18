"""docs/behaviors.md is generated from the schema tables and must stay in sync with them."""

from __future__ import annotations

from ivpc.schemas.apps import APPS
from ivpc.schemas.behaviors import BEHAVIOR_SCHEMAS
from ivpc.schemas.gendoc import DOC_PATH, render


def test_behavior_reference_is_in_sync_with_the_schemas() -> None:
    assert DOC_PATH.exists(), "run: python -m ivpc.schemas.gendoc"
    assert DOC_PATH.read_text(encoding="utf-8") == render(), "run: python -m ivpc.schemas.gendoc"


def test_reference_names_every_behavior_app_and_parameter() -> None:
    text = render()
    for name, schema in BEHAVIOR_SCHEMAS.items():
        assert f"### {name}" in text
        for spec in schema.params:
            assert f"`{spec.name}`" in text, (name, spec.name)
    for app in APPS:
        assert f"### {app.name}" in text

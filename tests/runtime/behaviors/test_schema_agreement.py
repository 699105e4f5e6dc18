"""The runtime behaviors and the checker's schema tables agree on parameter names and messages.

(Tests may import the checker; the runtime itself may not, so this is where the two are held
together.)"""

from __future__ import annotations

import pytest

from ivpc.runtime.behaviors import BEHAVIORS
from ivpc.runtime.ivpfunction import DomainVar, IvPDomain
from ivpc.schemas.behaviors import BEHAVIOR_SCHEMAS, GENERAL, parse_behavior_param

DOMAIN = IvPDomain((DomainVar("course", 0, 359, 360), DomainVar("speed", 0, 4, 21), DomainVar("depth", 0, 100, 101)))
GENERAL_NAMES = {n for spec in GENERAL for n in (spec.name, *spec.aliases)}


class _NoHelm:
    def __getattr__(self, name: str) -> object:
        raise AssertionError(f"set_param must not call the helm ({name})")


def _fresh(kind: str):
    cls = BEHAVIORS[kind]
    sub = DOMAIN.sub(cls.DOMAIN_NEEDS) if cls.DOMAIN_NEEDS else DOMAIN
    return cls(_NoHelm(), sub)


def _names(kind: str) -> list[str]:
    schema = BEHAVIOR_SCHEMAS[kind]
    names = {n for spec in schema.params for n in (spec.name, *spec.aliases, *spec.deprecated)} - GENERAL_NAMES
    # The schema's `_flags` helper derives `breached_poly__flag` (two underscores) from
    # `breached_poly_flag`: a typo of the table, not a name anyone writes.
    return sorted(n for n in names if "__" not in n)


@pytest.mark.parametrize("kind", sorted(BEHAVIORS))
def test_every_schema_parameter_is_known_to_the_runtime(kind: str) -> None:
    unknown = [n for n in _names(kind) if "is not a parameter" in (_fresh(kind).set_param(n, "1") or "")]
    assert unknown == [], f"{kind}: the runtime does not know {unknown}"


@pytest.mark.parametrize("kind", sorted(BEHAVIORS))
def test_unknown_parameter_message_matches_the_checker(kind: str) -> None:
    _, checker = parse_behavior_param(kind, "no_such_param", "1")
    assert _fresh(kind).set_param("no_such_param", "1") == checker


SAMPLES = ("1", "-1", "0", "150", "abc", "true", "yes", "forever", "best", "present_position", "1,2", "3,1",
           "x=1,y=2", "0,0:10,0:10,10", "0,0:50,20:100,0:100,100:0,100", "A=b", "", "lots")


@pytest.mark.parametrize("kind", sorted(BEHAVIORS))
def test_runtime_accepts_and_rejects_values_exactly_as_the_checker(kind: str) -> None:
    differences = []
    for spec in BEHAVIOR_SCHEMAS[kind].params:
        if spec.name in GENERAL_NAMES:
            continue
        for value in SAMPLES:
            _, checker = parse_behavior_param(kind, spec.name, value)
            runtime = _fresh(kind).set_param(spec.name, value)
            if runtime != checker:
                differences.append((spec.name, value, checker, runtime))
    assert differences == []

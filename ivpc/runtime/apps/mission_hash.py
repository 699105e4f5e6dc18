"""pMissionHash: a name for this run of the mission, posted as MISSION_HASH.

Today's app (moos-ivp `ivp/src/pMissionHash/`, hash helpers in `lib_mbutil/HashUtils.cpp`) makes a
hash `YYMMDD-HHMMX-WORD-WORD` from the date, a random capital letter and two random words, and
posts every 30 s (the first time at its first iteration):

* `MISSION_HASH = mhash=<hash>,utc=<seconds>` (`mission_hash_var`, `off` to disable);
* `MHASH = <WORD-WORD>` (`mhash_short_var`; the app's help says MHASH_SHORT, its code posts MHASH);
* `RESET_MHASH` (any value) makes a new hash.

In a run the clock is the simulated one (UTC = mission seconds, as every time stamp of a run), and
the random letter and words come from the run's seeded generator, so the same `--seed` gives the
same hash. The word lists are ivpc's own (four-letter adjectives, nouns and names).

The helpers `hash_short`, `hash_lshort` and `hash_utc` read a hash the way pMissionEval's macros
do (`missionHashShort`, `missionHashLShort`, `missionHashUTC`).
"""

from __future__ import annotations

import random
import time

from ivpc.geometry import GeoOrigin
from ivpc.ir.models import ProcessConfig
from ivpc.runtime.apps.base import ConfigProblem, ConfigReader, SimApp
from ivpc.runtime.apps.postings import double_to_string
from ivpc.runtime.moosdb import Message
from ivpc.schemas.apps import MISSION_HASH

POST_INTERVAL = 30.0
_LETTERS = "ABCDEFGHIJKLMNPQRSTUVWXYZ"  # no O, as today's hashAlphaUpper
_ADJECTIVES = (
    "Able", "Airy", "Arch", "Avid", "Bold", "Busy", "Calm", "Cool", "Cozy", "Dark", "Deep", "Easy",
    "Epic", "Fair", "Fast", "Firm", "Flat", "Fond", "Free", "Glad", "Gold", "Good", "Gray", "Hale",
    "Hazy", "Idle", "Keen", "Kind", "Lean", "Live", "Long", "Loud", "Mild", "Neat", "Next", "Nice",
    "Open", "Pale", "Pure", "Rare", "Real", "Rich", "Ripe", "Safe", "Slim", "Soft", "Sure", "Tall",
    "Tidy", "True", "Vast", "Warm", "Wary", "Wide", "Wild", "Wise", "Zany",
)
_NOUNS = (
    "Bark", "Bass", "Beam", "Bell", "Bird", "Buoy", "Cape", "Cove", "Crab", "Dune", "Fern", "Fish",
    "Foam", "Gale", "Gull", "Hull", "Isle", "Keel", "Kelp", "Knot", "Lake", "Mast", "Mist", "Moon",
    "Pier", "Pond", "Reef", "Rock", "Sail", "Salt", "Sand", "Seal", "Ship", "Surf", "Tide", "Wave",
    "Wind", "Wren", "Alan", "Cleo", "Dora", "Ezra", "Finn", "Hugo", "Ines", "Ivan", "Jade", "Lena",
    "Milo", "Nora", "Omar", "Rosa", "Theo", "Yuri",
)


def make_hash(rng: random.Random, utc: float) -> str:
    """`YYMMDD-HHMMX-WORD-WORD` for the (simulated) UTC time `utc`."""
    stamp = time.strftime("%y%m%d-%H%M", time.gmtime(max(0.0, utc)))
    letter = _LETTERS[rng.randrange(len(_LETTERS))]
    return f"{stamp}{letter}-{rng.choice(_ADJECTIVES).upper()}-{rng.choice(_NOUNS).upper()}"


def _hash_field(full: str) -> str:
    """The `mhash=` field of a MISSION_HASH value, or the whole text (tokStringParse)."""
    if "mhash=" not in full:
        return full
    for part in full.split(","):
        pieces = part.split("=")
        if len(pieces) != 2:
            return ""
        if pieces[0].strip() == "mhash":
            return pieces[1].strip()
    return ""


def _after_two_dashes(mhash: str) -> str:
    for _ in range(2):
        mhash = mhash.partition("-")[2]
    return mhash


def hash_short(full: str) -> str:
    """`221103-0834K-FOXY-WEED` (or `mhash=...,utc=...`) -> `FOXY-WEED`."""
    return _after_two_dashes(_hash_field(full))


def hash_lshort(full: str) -> str:
    """`221103-0834K-FOXY-WEED` -> `K-FOXY-WEED` (the letter after the minute)."""
    mhash = _hash_field(full)
    letter = mhash[11] if len(mhash) > 12 else ""
    return f"{letter}-{_after_two_dashes(mhash)}"


def hash_utc_text(full: str) -> str:
    """The `utc=` field of a MISSION_HASH value, as written ("" when absent)."""
    for part in full.split(","):
        pieces = part.split("=")
        if len(pieces) != 2:
            return ""
        if pieces[0].strip() == "utc":
            return pieces[1].strip()
    return ""


class MissionHash(SimApp):
    """pMissionHash in simulated time (see the module docstring)."""

    def __init__(self, name: str, hash_var: str, short_var: str, rng: random.Random, app_tick: float) -> None:
        super().__init__(name, app_tick)
        self.hash_var = hash_var
        self.short_var = short_var
        self.rng = rng
        # what the block configured (the schema test compares it with the defaults spelled out)
        self.config = (hash_var, short_var, app_tick)
        self.mission_hash = ""
        self.short = ""
        self._last_post: float | None = None

    def _new_hash(self) -> None:
        now = self.now()
        made = make_hash(self.rng, now)
        self.mission_hash = f"mhash={made},utc={double_to_string(now, 2)}"
        self.short = hash_short(made)

    def on_startup(self) -> None:
        self._new_hash()
        self.register("RESET_MHASH")

    def on_new_mail(self, mail: list[Message]) -> None:
        if any(m.var == "RESET_MHASH" for m in mail):
            self._new_hash()

    def iterate(self) -> None:
        now = self.now()
        if self.hash_var and (self._last_post is None or now - self._last_post > POST_INTERVAL):
            self.notify(self.hash_var, self.mission_hash)
            if self.short_var:
                self.notify(self.short_var, self.short)
            self._last_post = now


def build_mission_hash(block: ProcessConfig, community: str, rng: random.Random, *,
                       origin: GeoOrigin | None = None) -> MissionHash | list[ConfigProblem]:
    r = ConfigReader(block, MISSION_HASH)
    variables: dict[str, str] = {}
    for name, default in (("MISSION_HASH_VAR", "MISSION_HASH"), ("MHASH_SHORT_VAR", "MHASH")):
        p = r.param(name)
        value = default if p is None else p.value
        if p is not None and (not value or any(c.isspace() for c in value)):
            r.problem(p, f"`{p.name} = {p.value}` is not one word; {default} is used", hint=f"write `{p.name} = {default}`")
            value = default
        variables[name] = "" if value.lower() == "off" else value
    app = MissionHash(block.app, variables["MISSION_HASH_VAR"], variables["MHASH_SHORT_VAR"], rng, r.app_tick())
    app.config_problems = r.problems
    return app

"""pAutoPoke: poke the mission once enough vehicles are connected.

Today's app (moos-ivp `ivp/src/pAutoPoke/`), run in a shoreside so a headless mission starts
itself: at its first iteration with `UFSB_NODE_COUNT >= required_nodes` (uFldShoreBroker's count
of connected vehicles; `required_nodes` defaults to 0, so without it the pokes go out at the first
iteration) it posts every `flag = VAR=value`, once. Values are typed as configured (a number is a
double). The app walks its block from the end of MOOS's reversed list: flags are posted in
reverse file order, and a repeated `required_nodes` keeps its first line. It never expands macros.

In a run, uFldShoreBroker's count is the runner's (ivpc.runtime.runner): a vehicle counts once
its first node report has reached the shoreside.
"""

from __future__ import annotations

import random

from ivpc.geometry import GeoOrigin
from ivpc.ir.models import ProcessConfig
from ivpc.ir.values import is_number_literal, strip_quotes
from ivpc.runtime.apps.base import R102, ConfigProblem, ConfigReader, SimApp
from ivpc.runtime.apps.postings import Posting, parse_var_data_pair, post
from ivpc.runtime.moosdb import Message
from ivpc.schemas.apps import AUTO_POKE


class AutoPoke(SimApp):
    """pAutoPoke in simulated time."""

    def __init__(self, name: str, flags: tuple[Posting, ...], required_nodes: int, app_tick: float) -> None:
        super().__init__(name, app_tick)
        self.flags = flags
        self.required_nodes = required_nodes
        self.config = (flags, required_nodes, app_tick)  # what the block configured
        self.total_nodes = 0
        self.posted_at: float | None = None

    def on_startup(self) -> None:
        self.register("UFSB_NODE_COUNT")

    def on_new_mail(self, mail: list[Message]) -> None:
        for message in mail:
            if message.var == "UFSB_NODE_COUNT" and isinstance(message.value, float):
                self.total_nodes = max(0, int(message.value))

    def iterate(self) -> None:
        if self.posted_at is None and self.total_nodes >= self.required_nodes:
            for item in self.flags:
                post(self, item)
            self.posted_at = self.now()


def build_auto_poke(block: ProcessConfig, community: str, rng: random.Random, *,
                    origin: GeoOrigin | None = None) -> AutoPoke | list[ConfigProblem]:
    r = ConfigReader(block, AUTO_POKE)
    flags: list[Posting] = []
    for p in reversed(r.all("flag")):  # processed last line first
        if not p.value:
            continue
        if p.value.strip() == "clearall":
            flags.clear()
            continue
        item = parse_var_data_pair(p.value)
        if item is None:
            r.problem(p, f"`{p.name} = {p.value}` is not VAR=value; the flag is dropped", code=R102,
                      hint="write e.g. `flag = DEPLOY_ALL = true`")
        else:
            flags.append(item)
    required = 0
    nodes = r.param("required_nodes")
    if nodes is not None:
        text = strip_quotes(nodes.value)
        if is_number_literal(text) and float(text) >= 0:
            required = int(float(text))  # setUIntOnString truncates
        else:
            r.problem(nodes, f"`{nodes.name} = {nodes.value}` is not a number >= 0; 0 is used (poke at once)",
                      hint="write e.g. `required_nodes = 2`")
    app = AutoPoke(block.app, tuple(flags), required, r.app_tick())
    app.config_problems = r.problems
    return app

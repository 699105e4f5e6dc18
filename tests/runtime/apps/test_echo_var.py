"""pEchoVar: echo (with the true/false swap) and flip, as its documentation and today's code say."""

from __future__ import annotations

from app_helpers import Posted, build, drive, problems_of

from ivpc.runtime.apps.echo_var import EchoVar, build_echo_var, swap_bool


def echo(body: str, pokes: list[tuple[float, str, str | float]], until: float = 5.0) -> list[Posted]:
    app = build("pEchoVar", "AppTick = 4\n" + body)
    assert isinstance(app, EchoVar)
    posts, _ = drive([app], until, pokes=pokes)
    return posts


def test_echo_republishes_every_post_at_the_next_iteration_keeping_its_type() -> None:
    posts = echo("echo = NAV_X -> X_POS\necho = NAV_X -> X_TOO", [(1.1, "NAV_X", 3.5), (1.2, "NAV_X", 4.0)])
    assert posts == [(1.25, "X_POS", 3.5), (1.25, "X_TOO", 3.5), (1.25, "X_POS", 4.0), (1.25, "X_TOO", 4.0)]


def test_echo_latest_only_keeps_the_last_post_between_iterations() -> None:
    posts = echo("echo = A -> B\necho_latest_only = true", [(1.1, "A", "one"), (1.2, "A", "two")])
    assert posts == [(1.25, "B", "two")]


def test_bang_arrow_swaps_true_and_false_in_their_spellings() -> None:
    posts = echo("echo = HOT !-> COLD", [(0.1, "HOT", "true"), (0.6, "HOT", "FALSE"), (1.1, "HOT", "True"),
                                         (1.6, "HOT", "tRuE"), (2.1, "HOT", "warm")])
    assert [v for _, _, v in posts] == ["false", "TRUE", "False", "false", "warm"]
    assert swap_bool("FALSE") == "TRUE" and swap_bool("fAlSe") == "true"


def test_a_chain_of_echoes_takes_one_iteration_per_link() -> None:
    posts = echo("echo = A -> B\necho = B -> C", [(0.1, "A", "x")])
    assert posts == [(0.25, "B", "x"), (0.5, "C", "x")]


def test_an_echo_cycle_disables_the_app() -> None:
    posts = echo("echo = A -> B\necho = B -> A", [(0.1, "A", "x")])
    assert posts == []
    assert any("cycle" in p.message for p in problems_of("pEchoVar", "echo = A -> B\necho = B -> C\necho = C -> A"))


def test_a_line_without_an_arrow_stops_the_app() -> None:
    from app_helpers import block_from

    result = build_echo_var(block_from("pEchoVar", "echo = NAV_X NAV_XPOS"), "alpha", __import__("random").Random(1))
    assert isinstance(result, list) and result[0].code.code == "R104"


FLIP = """flip:1 = source_variable = NODE_REPORT
flip:1 = dest_variable = SHORT_REPORT
flip:1 = dest_separator = #
flip:1 = X -> xpos
flip:1 = Y -> ypos
flip:1 = type == kayak"""


def test_flip_renames_fields_in_input_order_and_filters_by_value() -> None:
    posts = echo(FLIP, [(0.1, "NODE_REPORT", "NAME=abe,Y=-20,X=10,TYPE=KAYAK"),
                        (0.6, "NODE_REPORT", "NAME=ben,X=1,Y=2,TYPE=glider"),
                        (1.1, "NODE_REPORT", "NAME=cal,X=5,Y=6"),
                        (1.6, "NODE_REPORT", "NAME=dan,SPD=2")])
    # The filter compares without case; a report without the filtered field passes; one with no
    # component field posts nothing.
    assert posts == [(0.25, "SHORT_REPORT", "ypos=-20#xpos=10"), (1.25, "SHORT_REPORT", "xpos=5#ypos=6")]


def test_flip_ignores_doubles_and_unknown_lines() -> None:
    posts = echo(FLIP, [(0.1, "NODE_REPORT", 3.0)])
    assert posts == []
    problems = problems_of("pEchoVar", "flip:1 = nonsense\nflip = source_variable = A")
    assert [p.code.code for p in problems] == ["R102", "R102"]


def test_conditions_have_no_effect_in_todays_app() -> None:
    posts = echo("echo = A -> B\ncondition = GATE = open", [(0.1, "A", "x"), (0.6, "GATE", "closed"), (1.1, "A", "y")])
    assert [v for _, _, v in posts] == ["x", "y"]

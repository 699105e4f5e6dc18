"""pMissionEval: what its documentation promises (pass, fail, a lead condition that never holds,
fail before pass, chained aspects, report columns with macros, mail flags), and a property test
holding the grade to the definition of a LogicTestSequence over constant values."""

from __future__ import annotations

from app_helpers import Posted, build, drive, problems_of
from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.runtime.apps.mission_eval import MissionEval
from ivpc.runtime.apps.mission_hash import hash_lshort, hash_short
from ivpc.runtime.evaluation import overall_grade

BASE = "AppTick = 4\n"


def evaluate(body: str, until: float, pokes: list[tuple[float, str, str | float]] | None = None
             ) -> tuple[list[Posted], MissionEval]:
    app = build("pMissionEval", BASE + body)
    assert isinstance(app, MissionEval)
    posts, _ = drive([app], until, pokes=pokes)
    return posts, app


def by_var(posts: list[Posted], var: str) -> list[tuple[float, str | float]]:
    return [(t, v) for t, name, v in posts if name == var]


def test_pass_posts_result_flags_then_evaluated_then_pass_flags() -> None:
    body = """lead_condition = MISSION = complete
pass_condition = RETURN = false
fail_condition = IVPHELM_STATE = MALCONFIG
result_flag = EVAL_DONE = true
pass_flag = GRADE_VAR = pass
fail_flag = GRADE_VAR = fail"""
    posts, app = evaluate(body, 30.0, pokes=[(0.1, "RETURN", "false"), (10.1, "MISSION", "complete")])
    assert posts[0] == (0.0, "MISSION_RESULT", "pending")
    assert posts[1] == (0.0, "MISSION_LCHECK_STAT", "unmet_lead_cond: [MISSION=complete]")
    # The lead variable arrives at 10.1 and is read at the next iteration (4 Hz: 10.25).
    assert [p for p in posts if p[0] > 0] == [
        (10.25, "EVAL_DONE", "true"), (10.25, "MISSION_EVALUATED", "true"), (10.25, "MISSION_RESULT", "pass"),
        (10.25, "GRADE_VAR", "pass"), (10.25, "MISSION_LCHECK_STAT", "pass")]
    evaluation = app.evaluation()
    assert evaluation.grade == "pass" and evaluation.time == 10.25
    assert evaluation.decision is not None and evaluation.decision.kind == "lead"
    assert evaluation.decision.condition == "MISSION=complete"


def test_unmet_pass_condition_fails() -> None:
    body = "lead_condition = DONE = true\npass_condition = WPT_INDEX = 3\nfail_flag = X = failed\npass_flag = X = ok"
    posts, app = evaluate(body, 10.0, pokes=[(1.0, "WPT_INDEX", 2.0), (2.0, "DONE", "true")])
    assert by_var(posts, "MISSION_RESULT")[-1] == (2.25, "fail")
    assert by_var(posts, "X") == [(2.25, "failed")]
    assert by_var(posts, "MISSION_LCHECK_STAT")[-1] == (2.25, "unmet_pass_cond: [WPT_INDEX=3]")
    decision = app.evaluation().decision
    assert decision is not None and (decision.kind, decision.condition) == ("pass", "WPT_INDEX=3")


def test_a_fail_condition_fails_even_when_every_pass_condition_holds() -> None:
    body = "lead_condition = DONE = true\npass_condition = A = 1\nfail_condition = B = 1\nfail_condition = C = 1"
    posts, app = evaluate(body, 10.0, pokes=[(0.0, "A", 1.0), (0.0, "C", 1.0), (2.9, "DONE", "true")])
    assert by_var(posts, "MISSION_RESULT")[-1] == (3.0, "fail")
    assert by_var(posts, "MISSION_LCHECK_STAT")[-1] == (3.0, "met_fail_cond: [C=1]")
    assert app.evaluation().describe() == "fail at 3.0 s: the fail condition C=1 held when evaluated"


def test_a_lead_condition_that_never_holds_leaves_the_mission_pending() -> None:
    posts, app = evaluate("lead_condition = MISSION = complete\npass_condition = A = 1\nresult_flag = R = 1", 60.0,
                          pokes=[(5.0, "MISSION", "incomplete")])
    assert not app.evaluated
    assert by_var(posts, "MISSION_EVALUATED") == [] and by_var(posts, "R") == []
    evaluation = app.evaluation()
    assert evaluation.grade == "pending" and evaluation.time is None and evaluation.report_line is None
    assert evaluation.decision is not None and evaluation.decision.kind == "waiting"
    assert evaluation.decision.condition == "MISSION=complete"
    assert overall_grade([evaluation]) == "pending"


def test_evaluation_is_a_snapshot_when_the_lead_condition_first_holds() -> None:
    # The pass condition becomes true a second after the lead: too late, as in today's app.
    posts, _ = evaluate("lead_condition = DONE = true\npass_condition = A = 1", 10.0,
                        pokes=[(2.0, "DONE", "true"), (3.0, "A", 1.0)])
    assert by_var(posts, "MISSION_RESULT")[-1] == (2.25, "fail")
    assert len(by_var(posts, "MISSION_EVALUATED")) == 1  # posted once


def test_chained_aspects_each_take_an_iteration_and_the_first_failure_decides() -> None:
    body = """lead_condition = STAGE = 1
pass_condition = A = 1
lead_condition = STAGE = 2
pass_condition = B = 1"""
    posts, app = evaluate(body, 20.0, pokes=[(0.0, "A", 1.0), (1.0, "STAGE", 1.0), (5.0, "STAGE", 2.0), (5.0, "B", 1.0)])
    stats = by_var(posts, "MISSION_LCHECK_STAT")
    assert stats == [(0.0, "unmet_lead_cond: [STAGE=1]"), (1.25, "pass"), (1.5, "unmet_lead_cond: [STAGE=2]"),
                     (5.25, "pass")]
    assert by_var(posts, "MISSION_RESULT")[-1] == (5.25, "pass")
    decision = app.evaluation().decision
    assert decision is not None and decision.aspect == 1 and decision.condition == "STAGE=2"
    # The second aspect fails: the mission fails at once.
    posts, app = evaluate(body, 20.0, pokes=[(0.0, "A", 1.0), (1.0, "STAGE", 1.0), (5.0, "STAGE", 2.0)])
    assert by_var(posts, "MISSION_RESULT")[-1] == (5.25, "fail")
    assert by_var(posts, "MISSION_LCHECK_STAT")[-1] == (5.25, "unmet_pass_cond: [B=1]")


def test_report_columns_expand_macros_in_the_app_line_format() -> None:
    body = """lead_condition = DONE = true
report_file = results.txt
mission_form = alpha_tsp
mission_mod = mod1
prereport_column = form=$[MISSION_FORM]
prereport_column = mhash=$[MHASH_SHORT]
report_column = grade=$[GRADE]
report_column = mmod=$[MMOD]
report_column = score=$[SCORE]
report_column = name=$[WHO]
report_column = missing=$[NEVER_POSTED]
report_column = wall=$[WALL_TIME]"""
    posts, app = evaluate(body, 20.0, pokes=[(1.0, "SCORE", 2.0 / 3.0), (1.0, "WHO", "abe"), (4.0, "DONE", "true")])
    evaluation = app.evaluation()
    assert evaluation.report_columns == ("grade=pass", "mmod=mod1", "score=0.667", "name=abe",
                                         "missing=$[NEVER_POSTED]", "wall=4.25")
    assert evaluation.report_line == "grade=pass  mmod=mod1  score=0.667  name=abe  missing=$[NEVER_POSTED]  wall=4.25"
    # Without a MISSION_HASH the pre-report goes out just before the report line.
    assert [w.text for w in evaluation.writes] == ["form=alpha_tsp  mhash=[]  ", evaluation.report_line + "\n"]
    # The macros' variables are subscribed to; the app's own macros are not.
    subscribed = set(app.reads())
    assert {"SCORE", "WHO", "NEVER_POSTED", "DONE"} <= subscribed and "MISSION_FORM" not in subscribed


def test_csp_format_and_the_mission_hash_in_the_pre_report() -> None:
    body = """lead_condition = DONE = true
report_file = out.txt
report_line_format = csp
prereport_column = mhash=$[MHASH_SHORT]
report_column = grade=$[GRADE]
report_column = l=$[MHASH_LSHORT]
report_column = utc=$[MHASH_UTC]"""
    mhash = "mhash=240121-1540N-LIVE-GULL,utc=170528.23"
    _, app = evaluate(body, 20.0, pokes=[(2.0, "MISSION_HASH", mhash), (6.0, "DONE", "true")])
    evaluation = app.evaluation()
    assert evaluation.report_line == "grade=pass, l=N-LIVE-GULL, utc=170528.23"
    # The pre-report is written as soon as the hash arrives, long before the evaluation.
    assert [(w.time, w.text) for w in evaluation.writes] == [(2.25, "mhash=[LIVE-GULL]  "),
                                                             (6.25, evaluation.report_line + "\n")]
    assert hash_short(mhash) == "LIVE-GULL" and hash_lshort("240121-1540N-LIVE-GULL") == "N-LIVE-GULL"


def test_flags_expand_variables_and_keep_their_types() -> None:
    body = """lead_condition = DONE = true
result_flag = COUNT = 3
result_flag = NOTE = hits=$[HITS]
result_flag = clearall
result_flag = SCORE = $[HITS]
pass_flag = QUOTED = "7"
"""
    posts, _ = evaluate(body, 10.0, pokes=[(0.0, "HITS", 12.0), (1.0, "DONE", "true")])
    assert by_var(posts, "COUNT") == [] and by_var(posts, "NOTE") == []  # cleared
    assert by_var(posts, "SCORE") == [(1.25, "12")]  # a string flag stays a string, expanded
    assert by_var(posts, "QUOTED") == [(1.25, "7")]


def test_mail_flags_count_their_mail() -> None:
    body = "lead_condition = DONE = true\nmailflag = @BHV_ERROR # ERR_SEEN = true\nmailflag = @BHV_ERROR # ERRS = $[CNT]"
    posts, _ = evaluate(body, 10.0, pokes=[(1.0, "BHV_ERROR", "x"), (3.0, "BHV_ERROR", "y")])
    assert by_var(posts, "ERR_SEEN") == [(1.25, "true"), (3.25, "true")]
    assert by_var(posts, "ERRS") == [(1.25, "1"), (3.25, "2")]


def test_an_aspect_without_lead_is_evaluated_at_once() -> None:
    posts, _ = evaluate("pass_condition = A = 1", 5.0)
    assert by_var(posts, "MISSION_RESULT") == [(0.0, "pending"), (0.0, "fail")]


def test_configuration_problems_are_reported() -> None:
    problems = problems_of("pMissionEval", "lead_condition = (A = 1\npass_condition = B = 1\nresult_flag = oops")
    codes = sorted(p.code.code for p in problems)
    assert codes == ["R100", "R102", "R102"]  # a lead that does not parse, the flag, then no lead left
    assert any("no lead_condition" in p.message for p in problems)


# ------------------------------------------------------------------------------------ property

VARS = ("A", "B", "C")
_relation = st.tuples(st.sampled_from(VARS), st.sampled_from(("0", "1")))
_aspect = st.tuples(st.lists(_relation, min_size=1, max_size=2), st.lists(_relation, max_size=2),
                    st.lists(_relation, max_size=2))


def _definition(aspects: list[tuple[list[tuple[str, str]], ...]], values: dict[str, float]) -> str:
    """The grade of a LogicTestSequence whose variables never change."""
    def holds(rel: tuple[str, str]) -> bool:
        return values[rel[0]] == float(rel[1])

    for lead, passes, fails in aspects:
        if not all(holds(r) for r in lead):
            return "pending"
        if not all(holds(r) for r in passes) or any(holds(r) for r in fails):
            return "fail"
    return "pass"


@settings(max_examples=60, deadline=None)
@given(st.lists(_aspect, min_size=1, max_size=3), st.fixed_dictionaries({v: st.sampled_from((0.0, 1.0)) for v in VARS}))
def test_the_grade_is_the_logic_test_sequence_over_constant_values(
        aspects: list[tuple[list[tuple[str, str]], ...]], values: dict[str, float]) -> None:
    lines = []
    for lead, passes, fails in aspects:
        lines += [f"lead_condition = {v} = {x}" for v, x in lead]
        lines += [f"pass_condition = {v} = {x}" for v, x in passes]
        lines += [f"fail_condition = {v} = {x}" for v, x in fails]
    _, app = evaluate("\n".join(lines), 5.0, pokes=[(0.0, v, x) for v, x in values.items()])
    assert app.evaluation().grade == _definition(aspects, values)

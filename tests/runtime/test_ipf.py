"""The BHV_IPF string, its packets and the .ipp file, against shared/notes/ipf-format.md."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.runtime.ipf import (
    Demuxer,
    accumulate_decimal,
    decode_ipf,
    encode_ipf,
    format_coefficient,
    format_compact,
    helm_packet_id,
    ipf_to_packets,
    packets_to_ipfs,
    parse_ipp,
    read_ipp,
    write_ipp,
)
from ivpc.runtime.ivpfunction import DomainVar, IvPDomain, IvPFunction
from ivpc.runtime.solver import Solver

SPEED = IvPDomain((DomainVar("speed", 0, 4, 21),))
XY = IvPDomain((DomainVar("x", -5, 5, 11), DomainVar("y", 0, 2.5, 6)))
EXAMPLE_2 = (
    "H,0,,2,3,1,12.5,D,x;-5;5;11:y;0;2.5;6,G,3,1,F,0,4,0,5,1.5,-0.25,12.,5,10,0,2,-2.1235,0,40.,"
    "X4,10,3,5,0.0000,3.,-7.5"
)


@pytest.mark.parametrize(
    ("value", "text"), [(150, "150"), (12.5, "12.5"), (0.333333, "0.33333"), (-5, "-5"), (2.5, "2.5"), (0, "0")]
)
def test_compact_decimal(value: float, text: str) -> None:
    assert format_compact(value) == text


@pytest.mark.parametrize(
    ("value", "text"),
    [
        (100, "100."), (12, "12."), (-20, "-20."), (3, "3."), (1.5, "1.5"), (-0.25, "-0.25"), (0.05, "0.05"),
        (0.0001, "0.0001"), (-2.123456, "-2.1235"), (40.00004, "40."), (1e-5, "0.0000"), (-1e-5, "-0.0000"),
        (0.0, "0"), (-0.0, "0"),
    ],
)
def test_coefficient_format(value: float, text: str) -> None:
    assert format_coefficient(value) == text


def test_decoder_accumulates_digits_like_the_helm() -> None:
    assert accumulate_decimal("0.3") == 0.30000000000000004 != 0.3
    assert accumulate_decimal("0.7") == 0.7000000000000001
    assert accumulate_decimal("-2.1235") == -2.1235000000000004
    assert accumulate_decimal("12.") == 12.0 and accumulate_decimal("-0.0000") == 0.0


def test_zaic_leq_example_encodes_and_loses_its_tie_breakers() -> None:
    # §5.1: in memory the ±1e-5 slopes exist; the string prints them as 0.0000 / -0.0000.
    fn = IvPFunction(
        SPEED,
        np.array([[0], [5], [6], [11]], dtype=np.int32),
        np.array([[4], [5], [10], [20]], dtype=np.int32),
        np.array([[1e-5, 100], [0, 110], [-20, 200], [-1e-5, 0]], dtype=np.float64),
        pwt=150,
        context="bhv_spd",
    )
    encoded = encode_ipf(fn)
    assert encoded == (
        "H,7,bhv_spd,1,4,1,150,D,speed;0;4;21,G,20,F,0,4,0.0000,100.,5,5,0,110.,6,10,-20.,200.,11,20,-0.0000,0"
    )
    decoded = decode_ipf(encoded)
    assert decoded.function is not None and not decoded.diagnostics
    assert encode_ipf(decoded.function) == (
        "H,7,bhv_spd,1,4,1,150,D,speed;0;4;21,G,20,F,0,4,0,100.,5,5,0,110.,6,10,-20.,200.,11,20,0,0"
    )


def test_hand_made_example_decodes_exclusive_bounds_and_grid() -> None:
    decoded = decode_ipf(EXAMPLE_2)
    fn = decoded.function
    assert fn is not None and not decoded.diagnostics
    assert fn.context == "" and fn.pwt == 12.5 and fn.grid == (3, 1) and fn.pieces == 3
    assert fn.domain == XY
    assert fn.lo[2].tolist() == [5, 3] and fn.hi[2].tolist() == [10, 5]  # X4 = index 5 inclusive
    assert fn.coef[1, 0] == -2.1235000000000004 and fn.coef[1, 2] == 40.0
    exact = decode_ipf(EXAMPLE_2, exact_numbers=True).function
    assert exact is not None and exact.coef[1, 0] == -2.1235


def test_worked_problem_file_solves_to_the_upstream_optimum() -> None:
    text = (
        "# worked example 2\n"
        "domain = x,-5,5,11:y,0,2.5,6\n"
        f"ipf = {EXAMPLE_2}\n"
        "ipf = H,5,plane,2,1,1,100,D,x;-5;5;11:y;0;2.5;6,G,10,5,F,0,10,0,5,-1.,2.,5.   // a comment\n"
    )
    read = parse_ipp(text, "example.ipp")
    assert read.problem is not None and not read.diagnostics
    assert [f.context for f in read.problem.functions] == ["", "plane"]
    result = Solver(read.problem.domain, read.problem.functions).solve()
    assert result.index == (0, 5) and result.point == (-5.0, 2.5)
    assert result.value == pytest.approx(1634.375, rel=1e-12)


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("X,0,,1,1,1,100,D,speed;0;4;21,G,20,F,0,20,0,1.", "starts 'H"),
        ("H,0,,1,2,1,100,D,speed;0;4;21,G,20,F,0,20,0,1.", "2 piece(s)"),
        ("H,0,,2,1,1,100,D,speed;0;4;21,G,20,F,0,20,0,1.", "2 dimension(s) but the domain has 1"),
        ("H,0,,1,1,1,100,D,speed;0;4;21,G,20,F,0,21,0,1.", "outside 0..20"),
        ("H,0,,1,1,1,100,D,speed;0;4;21,G,20,F,0,20,0,1e5", "not a decimal"),
        ("H,0,,1,1,3,100,D,speed;0;4;21,G,20,F,0,20,0,1.", "degree 3"),
        ("H,0,,1,1,1,100,D,speed;5;4;21,G,20,F,0,20,0,1.", "above high"),
        ("H,0,,1,1,1,100,D,speed;0;4;21,F,0,20,0,1.", "expected 'G'"),
    ],
)
def test_malformed_strings_are_diagnostics(text: str, fragment: str) -> None:
    from ivpc.ir.span import Span

    decoded = decode_ipf(text, span=Span(file="p.ipp", line=3, col=1))
    assert decoded.function is None
    assert [d.code for d in decoded.diagnostics] == ["R801"]
    assert fragment in decoded.diagnostics[0].message
    assert str(decoded.diagnostics[0].span) == "p.ipp:3:1"


def test_empty_exclusive_piece_is_dropped_with_a_warning() -> None:
    decoded = decode_ipf("H,0,,1,2,1,100,D,speed;0;4;21,G,20,F,X4,X5,0,1.,0,20,0,2.")
    assert decoded.function is not None and decoded.function.pieces == 1
    assert [d.code for d in decoded.diagnostics] == ["R804"]


def test_packets_split_and_reassemble() -> None:
    body = 2000 - (len("waypt^17") + 50)
    long_string = "H," + "7" * (2 * body + 100)
    packets = ipf_to_packets(long_string, helm_packet_id("waypt", 17))
    assert len(packets) == len(long_string) // body + 1 == 3
    assert packets[0].startswith("P,waypt^17,3,1,") and len(packets[0]) == len("P,waypt^17,3,1,") + body
    other = ipf_to_packets("H,short", "loiter^17")
    # out of order and interleaved with another behavior's packets
    done, diagnostics = packets_to_ipfs([packets[2], other[0], packets[0], packets[1]])
    assert not diagnostics
    assert done == [("loiter^17", "H,short"), ("waypt^17", long_string)]


def test_exact_multiple_of_the_body_gets_an_empty_last_packet() -> None:
    body = 2000 - (len("a^1") + 50)
    packets = ipf_to_packets("x" * body, "a^1")
    assert len(packets) == 2 and packets[1] == "P,a^1,2,2,"
    assert packets_to_ipfs(packets)[0] == [("a^1", "x" * body)]


def test_bad_packets_are_diagnostics() -> None:
    demuxer = Demuxer()
    for packet in ("Q,a,1,1,x", "P,a,2,3,x"):
        result, diagnostics = demuxer.add(packet)
        assert result is None and [d.code for d in diagnostics] == ["R805"]
    demuxer.add("P,b,2,1,x")
    assert demuxer.pending() == ["b"]
    assert demuxer.add("P,b,3,2,y")[1][0].code == "R805"


def test_problem_file_errors_point_at_their_line(tmp_path: Path) -> None:
    read = parse_ipp("domian = x,0,9,10\n\nipf = \n", "bad.ipp")
    assert read.problem is None
    codes = {(d.code, d.span.line if d.span else 0) for d in read.diagnostics}
    assert ("R802", 1) in codes and ("R802", 3) in codes and any(c == "R803" for c, _ in codes)
    assert "did you mean 'domain'" in (read.diagnostics[0].hint or "")
    shape = parse_ipp("domain = x,0,9,10:y,0,1,2\nipf = H,0,,1,1,1,1,D,x;0;9;10,G,9,F,0,9,0,1.\n", "s.ipp")
    assert shape.problem is None and [d.code for d in shape.diagnostics] == ["R803"]
    missing = read_ipp(tmp_path / "missing.ipp")
    assert missing.problem is None and missing.diagnostics[0].code == "R802"


@st.composite
def functions(draw: st.DrawFn) -> IvPFunction:
    dim = draw(st.integers(1, 3))
    domain = IvPDomain(tuple(
        DomainVar(f"v{d}", draw(st.integers(-50, 50)) / 4, 20.0 + d, draw(st.integers(2, 30))) for d in range(dim)
    ))
    n = draw(st.integers(1, 6))
    lo = np.array([[draw(st.integers(0, v.points - 1)) for v in domain.vars] for _ in range(n)], dtype=np.int32)
    hi = np.array([[draw(st.integers(int(lo[p, d]), v.points - 1)) for d, v in enumerate(domain.vars)]
                   for p in range(n)], dtype=np.int32)
    # coefficients of at most 4 decimals, not in the band that prints as 0.0000
    coef = np.array([[draw(st.integers(-10**7, 10**7)) / 10**4 for _ in range(dim + 1)] for _ in range(n)])
    return IvPFunction(domain, lo, hi, coef, pwt=draw(st.integers(1, 10**7)) / 10**5,
                       context=draw(st.text("abc_:^0123456789", max_size=12)))


@settings(max_examples=200, deadline=None)
@given(functions())
def test_encoding_is_stable_after_one_round_trip(fn: IvPFunction) -> None:
    encoded = encode_ipf(fn)
    decoded = decode_ipf(encoded)
    assert decoded.function is not None and not decoded.diagnostics
    assert encode_ipf(decoded.function) == encoded
    again = decoded.function
    assert np.array_equal(again.lo, fn.lo) and np.array_equal(again.hi, fn.hi)
    assert np.allclose(again.coef, fn.coef, atol=1e-9) and again.context == fn.context
    packets = ipf_to_packets(encoded, "b^1")
    assert packets_to_ipfs(packets)[0] == [("b^1", encoded)]


def test_write_ipp_round_trips(tmp_path: Path) -> None:
    fn = decode_ipf(EXAMPLE_2).function
    assert fn is not None
    path = tmp_path / "out.ipp"
    write_ipp(path, XY, [fn], comment="written by a test")
    text = path.read_text()
    assert text.startswith("# written by a test\ndomain = x,-5,5,11:y,0,2.5,6\nipf = H,0,,2,3,1,12.5,")
    read = read_ipp(path)
    assert read.problem is not None and read.problem.domain == XY
    assert np.array_equal(read.problem.functions[0].lo, fn.lo)


@settings(max_examples=100, deadline=None)
@given(
    st.text("H,0123456789.-;:abcX", min_size=0, max_size=6000),
    st.text("abc_", min_size=1, max_size=30).map(lambda name: helm_packet_id(name, 7)),
    st.randoms(use_true_random=False),
)
def test_packets_reassemble_in_any_order(text: str, packet_id: str, rng: object) -> None:
    import random

    assert isinstance(rng, random.Random)
    packets = ipf_to_packets(text, packet_id)
    body = 2000 - (len(packet_id) + 50)
    assert len(packets) == len(text) // body + 1
    assert all(len(p) <= 2000 for p in packets)
    rng.shuffle(packets)
    demuxer = Demuxer()
    results = [demuxer.add(p) for p in packets]
    finished = [r for r, diagnostics in results if r is not None]
    assert finished == [(packet_id, text)] and all(not d for _, d in results)
    assert demuxer.pending() == []


def test_degree_zero_pieces_carry_one_constant() -> None:
    text = "H,4,flat,1,2,0,2,D,speed;0;4;21,G,20,F,0,9,7.5,10,20,-3."
    decoded = decode_ipf(text)
    fn = decoded.function
    assert fn is not None and not decoded.diagnostics and fn.degree == 0
    assert fn.coef.tolist() == [[0.0, 7.5], [0.0, -3.0]]
    assert encode_ipf(fn) == text
    result = Solver(SPEED, [fn]).solve()
    assert result.index == (9,) and result.value == 15.0  # weight 2 * 7.5; ties -> greatest index


def test_differently_named_function_variables_are_matched_by_position() -> None:
    read = parse_ipp("domain = x,0,9,10\nipf = H,0,,1,1,1,1,D,course;0;9;10,G,9,F,0,9,1.,0\n", "n.ipp")
    assert read.problem is not None
    assert [(d.code, d.severity.value) for d in read.diagnostics] == [("R803", "warning")]
    assert Solver(read.problem.domain, read.problem.functions).solve().point == (9.0,)

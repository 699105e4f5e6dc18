"""What the runtime behaviors share: parameter tables, compass geometry, ZAIC shortcuts, contacts.

Parameter values are judged first by the schema tables the checker uses (`ivpc.schemas`, outside
the checker, so the layer rule holds): a bad value gets the checker's message ("`<param>`:
<why>", "`<name>` is not a parameter of <KIND>"), so an `updates` post with a bad value gives the
text a user already saw from `ivpc check`. The behaviors' own setters (built from
`ivpc.ir.values` / `ivpc.geometry` parsers, in the same words) then apply the value.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal, TypeVar

from ivpc import geometry
from ivpc.ir import values
from ivpc.ir.values import Invalid, NumberRange, Parsed, ParseResult
from ivpc.runtime.behavior import Behavior, ContactState
from ivpc.runtime.behaviors.cpa import Track
from ivpc.runtime.coupler import couple
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction
from ivpc.runtime.polyops import angle360 as angle360  # folded with fmod (one copy)
from ivpc.runtime.reflector import ReflectorSpec, UnderlyingFunction, reflect
from ivpc.runtime.zaic import BuildError, PeakComponent, zaic_peak
from ivpc.schemas.behaviors import behavior_schema, parse_behavior_param
from ivpc.schemas.kinds import IGNORED

Setter = Callable[[str, object], str | None]
T = TypeVar("T")

# ---------------------------------------------------------------------------------------------
# Compass geometry (x east, y north, headings in degrees clockwise from north)


def angle180(degrees: float) -> float:
    """An angle folded into (-180, 180]."""
    folded = angle360(degrees)
    return folded - 360.0 if folded > 180.0 else folded


class CpaRangePairs:
    """The two distance pairs of the CPA avoidance behaviors (AvoidCollision, AvdColregs): each end
    moves the other so that low <= high, the line read last winning (today's
    setMinPartOfPairOnString / setMaxPartOfPairOnString)."""

    pwt_inner_dist: float
    pwt_outer_dist: float
    min_util_cpa_dist: float
    max_util_cpa_dist: float

    def _set_inner(self, value: float) -> None:
        self.pwt_inner_dist = value
        self.pwt_outer_dist = max(self.pwt_outer_dist, value)

    def _set_outer(self, value: float) -> None:
        self.pwt_outer_dist = value
        self.pwt_inner_dist = min(self.pwt_inner_dist, value)

    def _set_min_util(self, value: float) -> None:
        self.min_util_cpa_dist = value
        self.max_util_cpa_dist = max(self.max_util_cpa_dist, value)

    def _set_max_util(self, value: float) -> None:
        self.max_util_cpa_dist = value
        self.min_util_cpa_dist = min(self.min_util_cpa_dist, value)


def heading_gap(a: float, b: float) -> float:
    """The unsigned difference of two headings, in [0, 180]."""
    return abs(angle180(a - b))


def bearing(x0: float, y0: float, x1: float, y1: float) -> float:
    """Compass bearing from (x0, y0) to (x1, y1), in [0, 360); 0 when the points coincide."""
    if x0 == x1 and y0 == y1:
        return 0.0
    return angle360(math.degrees(math.atan2(x1 - x0, y1 - y0)))


def project(x: float, y: float, heading: float, distance: float) -> tuple[float, float]:
    """The point `distance` metres from (x, y) along compass `heading`."""
    rad = math.radians(heading)
    return x + distance * math.sin(rad), y + distance * math.cos(rad)


def perpendicular_foot(px: float, py: float, a: tuple[float, float], b: tuple[float, float]) -> tuple[float, float]:
    """The point of segment a-b nearest to (px, py) (the foot of the perpendicular, clamped)."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    if length2 == 0.0:
        return a
    t = max(0.0, min(1.0, ((px - a[0]) * dx + (py - a[1]) * dy) / length2))
    return a[0] + t * dx, a[1] + t * dy


def fmt(value: float, digits: int = 2) -> str:
    """A number as the helm prints it in status strings: no trailing zeros, no `-0`."""
    text = f"{value:.{digits}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def circle_spec(x: float, y: float, radius: float, label: str, points: int = 16) -> str:
    """A VIEW_POLYGON string approximating a circle (StationKeep's inner/outer radii)."""
    vertices = ":".join(f"{fmt(px)},{fmt(py)}" for px, py in
                        (project(x, y, 360.0 * k / points, radius) for k in range(points)))
    return f"{vertices}:label,{label}"


def polygon_spec(vertices: Sequence[tuple[float, float]], label: str, active: bool = True) -> str:
    shape = ":".join(f"{fmt(x)},{fmt(y)}" for x, y in vertices)
    return f"{shape}:label,{label}" + ("" if active else ":active,false")


def point_spec(x: float, y: float, label: str, active: bool = True) -> str:
    return f"x={fmt(x)},y={fmt(y)},label={label}" + ("" if active else ",active=false")


# ---------------------------------------------------------------------------------------------
# Parameter tables
#
# A setter gets the text of a line and the value the shared schema parsed from it (`typed`: what
# today's helm uses, e.g. a negative depth already clipped to 0, or a keyword such as `current`).
# Values the schema refuses never reach a setter, so the setters below only assign; `parsed_setter`
# reads the text again with a parser of its own, which must accept whatever the schema accepts
# (tests/runtime/behaviors/test_schema_agreement.py holds the two together).


def _bad(name: str, problem: Invalid) -> str:
    return f"`{name}`: {problem.message}"


def _ignore(_value: object) -> None:
    """The assignment of a parameter that is checked but has no effect."""


def ignored_number(name: str) -> Setter:
    return number_setter(name, _ignore)


def ignored_bool(name: str) -> Setter:
    return bool_setter(name, _ignore)


def ignored_polygon(name: str) -> Setter:
    return parsed_setter(name, geometry.parse_polygon, _ignore)


def number_setter(name: str, assign: Callable[[float], None]) -> Setter:
    """A numeric parameter: the schema's number (ranges and clipping are the schema's)."""

    def setter(text: str, typed: object) -> str | None:
        if isinstance(typed, bool) or not isinstance(typed, int | float):
            return f"`{name}`: `{text.strip()}` is not a number"
        assign(float(typed))
        return None

    return setter


NONNEG = NumberRange(low=0.0)
POSITIVE = NumberRange(low=0.0, low_inclusive=False)


def bool_setter(name: str, assign: Callable[[bool], None], current: Callable[[], bool] | None = None) -> Setter:
    """A boolean; `toggle` flips `current()` (and leaves the value as it is without `current`)."""

    def setter(text: str, typed: object) -> str | None:
        if typed == "toggle":
            if current is not None:
                assign(not current())
            return None
        if not isinstance(typed, bool):
            return f"`{name}`: `{text.strip()}` is not a boolean"
        assign(typed)
        return None

    return setter


def enum_setter(name: str, choices: Sequence[str], assign: Callable[[str], None]) -> Setter:
    def setter(text: str, typed: object) -> str | None:
        if typed not in choices:
            return f"`{name}`: `{text.strip()}` is not one of: {', '.join(choices)}"
        assign(str(typed))
        return None

    return setter


def text_setter(name: str, assign: Callable[[str], None]) -> Setter:
    """A string (variable name, suffix, contact): the schema's text."""

    def setter(text: str, typed: object) -> str | None:
        assign(typed if isinstance(typed, str) else text.strip())
        return None

    return setter


var_setter = text_setter


def typed_setter(assign: Callable[[object], str | None]) -> Setter:
    """The schema's value as it is, for a behavior that reads lists, pairs or keywords itself."""

    def setter(_text: str, typed: object) -> str | None:
        return assign(typed)

    return setter


def parsed_setter(name: str, parse: Callable[[str], ParseResult[T]], assign: Callable[[T], None]) -> Setter:
    def setter(text: str, _typed: object) -> str | None:
        parsed = parse(text)
        if isinstance(parsed, Invalid):
            # Accepted, not as written (a warning): the value the helm uses, when there is one.
            if parsed.warning_only and parsed.value is not None:
                assign(parsed.value)  # type: ignore[arg-type]
                return None
            return _bad(name, parsed)
        assign(parsed.value)
        return None

    return setter


def point_setter(name: str, assign: Callable[[tuple[float, float]], None]) -> Setter:
    def setter(text: str, typed: object) -> str | None:
        if not isinstance(typed, geometry.XYPoint):
            return f"`{name}`: `{text.strip()}` is not a point"
        assign((typed.x, typed.y))
        return None

    return setter


def flag_setter(name: str) -> Setter:
    """A behavior-specific `VAR=value` flag (`cycleflag`, `breached_poly_flag`): the schema checks
    it; the engine keeps every accepted `<kind>flag = VAR=value` line and posts them (macros
    expanded, through the helm's duplication filter unless repeatable, as today's postFlags) when
    the behavior calls `post_flags(kind)`."""

    def setter(_text: str, _typed: object) -> str | None:
        return None

    return setter


class ParamTableMixin(Behavior):
    """`set_param` from a table of setters: canonical names plus aliases, lower-case.

    A subclass fills `self.params` in its constructor with `self.accept(name, setter, *aliases)`.
    Parameters of today's helm that the runtime does not model are declared with
    `accept_unmodelled`: their values are still checked, and the first running iteration posts one
    BHV_WARNING naming those that were set, so a mission never silently loses a setting.
    """

    params: dict[str, tuple[str, Setter]]
    unmodelled_set: list[str]

    def __init_subclass__(cls, **kwargs: object) -> None:
        super().__init_subclass__(**kwargs)
        # Wrap each class's own on_run_state so the once-only warning about unmodelled
        # parameters needs no call in every behavior.
        own = cls.__dict__.get("on_run_state")
        if own is None:
            return

        def on_run_state(self: ParamTableMixin) -> IvPFunction | None:
            self._warn_unmodelled()
            result: IvPFunction | None = own(self)
            return result

        on_run_state.__doc__ = own.__doc__
        cls.on_run_state = on_run_state  # type: ignore[method-assign,assignment]

    def accept(self, name: str, setter: Setter, *aliases: str) -> None:
        if not hasattr(self, "params"):
            self.params = {}
        for key in (name, *aliases):
            self.params[key] = (name, setter)

    def accept_unmodelled(self, *names: str, check: Callable[[str], Setter] | None = None) -> None:
        """Parameters of today's helm accepted (value checked by `check(name)`, a setter factory,
        else any non-empty text) but without effect here; each name is its own canonical name."""
        for name in names:
            setter = check(name) if check is not None else text_setter(name, _ignore)
            self.accept(name, self._recording(name, setter))

    def _recording(self, name: str, check: Setter) -> Setter:
        def setter(text: str, typed: object) -> str | None:
            problem = check(text, typed)
            if problem is None:
                if not hasattr(self, "unmodelled_set"):
                    self.unmodelled_set = []
                if name not in self.unmodelled_set:
                    self.unmodelled_set.append(name)
            return problem

        return setter

    def _warn_unmodelled(self) -> None:
        names = getattr(self, "unmodelled_set", [])
        if names:
            self.warn(f"{self.KIND} parameter(s) not modelled by the ivpc runtime, ignored: {', '.join(names)}")
            self.unmodelled_set = []

    def set_param(self, name: str, value: str) -> str | None:
        """The shared schema (`ivpc.schemas`, the checker's tables) judges the value first, so a
        bad value gets exactly the checker's message; the behavior's setter then applies the value
        the schema parsed (what today's helm uses: clipped, or a keyword). A value the helm accepts
        and ignores (`ipf_type = bogus`) changes nothing."""
        key = name.strip().lower().removeprefix("_")
        typed: object = value.strip()
        if behavior_schema(self.KIND) is not None:
            typed, problem = parse_behavior_param(self.KIND, key, value)
            if problem is not None:
                return problem
            if typed is IGNORED:
                return None
        table: dict[str, tuple[str, Setter]] = getattr(self, "params", {})
        entry = table.get(key)
        if entry is None:
            return f"`{name.strip()}` is not a parameter of {self.KIND}"
        return entry[1](value, typed)

    def suffixed(self, var: str, suffix: str) -> str:
        """`VAR_SUFFIX` (the `post_suffix` rule: one `_` inserted, seed L4883-4889)."""
        return f"{var}_{suffix.upper()}" if suffix else var


# ---------------------------------------------------------------------------------------------
# ZAIC shortcuts


def peak(domain: IvPDomain, var: str, summit: float, peakwidth: float, basewidth: float,
         summitdelta: float = 0.0, *, minutil: float = 0.0, maxutil: float = 100.0,
         wrap: bool = False, extra: Sequence[PeakComponent] = (),
         combine: Literal["max", "sum"] = "max") -> IvPFunction | BuildError:
    """A ZAIC_PEAK over `var` (the first component plus any extra components)."""
    first = PeakComponent(summit, peakwidth, basewidth, summitdelta, minutil, maxutil)
    return zaic_peak(domain, var, (first, *extra), wrap=wrap, combine=combine)


def coupled(behavior: Behavior, first: IvPFunction | BuildError, second: IvPFunction | BuildError,
            first_weight: float = 50.0, second_weight: float = 50.0) -> IvPFunction | None:
    """Couple two one-variable functions; a build error becomes a BHV_WARNING and no function."""
    for part in (first, second):
        if isinstance(part, BuildError):
            behavior.warn(str(part))
            return None
    assert isinstance(first, IvPFunction) and isinstance(second, IvPFunction)
    result = couple(first, second, first_weight, second_weight, context=behavior.name)
    if isinstance(result, BuildError):
        behavior.warn(str(result))
        return None
    result.pwt = behavior.pwt
    return result


def single(behavior: Behavior, built: IvPFunction | BuildError, pwt: float | None = None) -> IvPFunction | None:
    if isinstance(built, BuildError):
        behavior.warn(str(built))
        return None
    built.pwt = behavior.pwt if pwt is None else pwt
    built.context = behavior.name
    return built


# ---------------------------------------------------------------------------------------------
# Range-based priority grade (seed-behaviors.md §9.3; upstream-runtime.md §4.6)

Grade = Literal["linear", "quadratic", "quasi"]


def graded(pct: float, grade: Grade) -> float:
    """Shape a 0..1 (or above, see AvoidCollision) relevance: pct, pct^2 or pct^1.5."""
    if pct <= 0.0:
        return 0.0
    if grade == "quadratic":
        return pct * pct
    if grade == "quasi":
        return float(pct ** 1.5)
    return pct


# ---------------------------------------------------------------------------------------------
# Contact behaviors (IvPContactBehavior; seed-behaviors.md §11.1)


@dataclass(frozen=True)
class ContactFix:
    """The contact as a behavior uses it this iteration: its (possibly extrapolated) track."""

    state: ContactState
    track: Track
    age: float  # seconds since the last report


def decayed_travel(speed: float, age: float, decay_start: float, decay_end: float) -> float:
    """Distance travelled `age` seconds after a report at `speed`, with the speed decaying
    linearly from `decay_start` to 0 at `decay_end` (Fig. 38). decay_end <= decay_start means no
    decay: the contact keeps its last speed."""
    if age <= 0.0:
        return 0.0
    if decay_end <= decay_start:
        return speed * age
    if age <= decay_start:
        return speed * age
    span = decay_end - decay_start
    ramp = min(age, decay_end) - decay_start
    # Integral of speed*(end - tau)/span from start to start+ramp.
    travelled_ramp = speed * (ramp - ramp * ramp / (2.0 * span))
    return speed * decay_start + travelled_ramp


def decayed_speed(speed: float, age: float, decay_start: float, decay_end: float) -> float:
    if decay_end <= decay_start or age <= decay_start:
        return speed
    if age >= decay_end:
        return 0.0
    return speed * (decay_end - age) / (decay_end - decay_start)


class ContactMixin(ParamTableMixin):
    """The shared contact parameters and the per-iteration contact lookup."""

    def init_contact_params(self, *, time_on_leg: float, extrapolate: bool = True) -> None:
        self.contact_name = ""
        self.extrapolate = extrapolate
        self.decay_start = 0.0
        self.decay_end = 0.0
        self.on_no_contact_ok = True
        self.time_on_leg = time_on_leg
        self.bearing_line_colors: str = ""
        self.accept("contact", text_setter("contact", self._set_contact))
        self.accept("extrapolate", bool_setter("extrapolate", self._set_extrapolate, lambda: self.extrapolate))
        self.accept("decay", typed_setter(self._set_decay))
        self.accept("on_no_contact_ok", bool_setter("on_no_contact_ok", self._set_no_contact_ok,
                                                    lambda: self.on_no_contact_ok))
        self.accept("time_on_leg", number_setter("time_on_leg", self._set_time_on_leg))
        self.accept("bearing_lines", text_setter("bearing_lines", self._set_bearing_lines), "bearing_line_config")
        self.accept("decay_end", number_setter("decay_end", self._set_decay_end))
        self.accept("bearing_line_show", bool_setter("bearing_line_show", self._set_bearing_line_show))
        # Contact filters and reporting options of today's helm (upstream-parsing.md §3.5).
        self.accept_unmodelled("bearing_line_label_show", "cnflag", "contact_type_required", "strict_ignore",
                               *(f"{side}_{what}" for side in ("match", "ignore") for what in ("name", "group", "type")))
        self.accept_unmodelled("match_region", "ignore_region", check=ignored_polygon)
        self.accept_unmodelled("exit_on_filter_group", "exit_on_filter_region", "exit_on_filter_vtype",
                               "no_alert_request", "post_per_contact_info", "use_plat_model", check=ignored_bool)

    def _set_contact(self, name: str) -> None:
        self.contact_name = name

    def _set_extrapolate(self, flag: bool) -> None:
        self.extrapolate = flag

    def _set_decay(self, pair: object) -> str | None:
        if not isinstance(pair, tuple) or len(pair) != 2:
            return f"`decay`: {pair!r} is not `start,end`"
        self.decay_start, self.decay_end = float(pair[0]), float(pair[1])
        return None

    def _set_no_contact_ok(self, flag: bool) -> None:
        self.on_no_contact_ok = flag

    def _set_time_on_leg(self, seconds: float) -> None:
        self.time_on_leg = seconds

    def _set_bearing_lines(self, text: str) -> None:
        self.bearing_line_colors = text

    def _set_decay_end(self, seconds: float) -> None:
        self.decay_end = seconds

    def _set_bearing_line_show(self, flag: bool) -> None:
        if flag and not self.bearing_line_colors:
            self.bearing_line_colors = "white"
        elif not flag:
            self.bearing_line_colors = ""

    def contact_info_vars(self) -> tuple[str, ...]:
        if not self.contact_name:
            return ()
        prefix = self.contact_name.upper() + "_NAV_"
        return tuple(prefix + f for f in ("X", "Y", "SPEED", "HEADING", "DEPTH", "UTC"))

    def resolve_contact(self) -> ContactFix | None:
        """The contact's track now, extrapolated from its last report unless `extrapolate` is
        false; None (after a warning, or an error when `on_no_contact_ok = false`) if unknown."""
        if not self.contact_name:
            self._no_contact("no contact name is set")
            return None
        if getattr(self, "registered_contact", "") != self.contact_name:
            # The contact may have been named by an update after the helm read info_vars().
            self.add_info_vars(*self.contact_info_vars())
            self.registered_contact = self.contact_name
        state = self.contact(self.contact_name)
        if state is None:
            self._no_contact(f"no contact info for {self.contact_name}")
            return None
        age = self.time_since(self.contact_name.upper() + "_NAV_X") or 0.0
        x, y, speed = state.x, state.y, state.speed
        if self.extrapolate and age > 0.0:
            travelled = decayed_travel(state.speed, age, self.decay_start, self.decay_end)
            x, y = project(state.x, state.y, state.heading, travelled)
            speed = decayed_speed(state.speed, age, self.decay_start, self.decay_end)
        return ContactFix(state, Track(x, y, angle360(state.heading), speed), age)

    def _no_contact(self, message: str) -> None:
        if self.on_no_contact_ok:
            self.warn(message)
        else:
            self.error(message)

    def ownship_track(self) -> Track | None:
        pose = self.ownship()
        if not pose.has_position:
            self.error("No ownship X/Y info in info_buffer")
            return None
        return Track(pose.x, pose.y, angle360(pose.heading), pose.speed)

    def post_bearing_line(self, own: Track, fix: ContactFix, relevance: float) -> None:
        """VIEW_SEGLIST from ownship to the contact, coloured by relevance when configured."""
        if not self.bearing_line_colors:
            return
        color = _bearing_color(self.bearing_line_colors, relevance)
        self.post("VIEW_SEGLIST",
                  f"{fmt(own.x)},{fmt(own.y)}:{fmt(fix.track.x)},{fmt(fix.track.y)}:label,{self.name}_bng"
                  f":edge_color,{color}:vertex_size,0")


def _bearing_color(spec: str, relevance: float) -> str:
    """The colour of the last `color:threshold` entry whose threshold the relevance reaches."""
    chosen = "white"
    for part in spec.split(","):
        color, _, threshold = part.strip().partition(":")
        number = values.parse_number(threshold) if threshold else Parsed(0.0)
        if isinstance(number, Invalid):
            continue
        if relevance >= number.value:
            chosen = color.strip()
    return chosen


def reflected(behavior: Behavior, fn: UnderlyingFunction, piece: dict[str, int], grid: dict[str, int],
              pwt: float, *, constant_in: tuple[str, ...] = ()) -> IvPFunction | None:
    """An IvP function approximating `fn` over the behavior's domain with uniform pieces of
    `piece` grid points per variable (build_info `uniform_piece`), `grid` the solver's cell hint;
    `constant_in` names variables `fn` does not depend on (the same function, fitted faster)."""
    domain = behavior.domain
    spec = ReflectorSpec(
        uniform_piece=tuple(piece.get(v.name, v.points) for v in domain.vars),
        uniform_grid=tuple(grid.get(v.name, v.points) for v in domain.vars),
        constant_in=constant_in,
    )
    built = reflect(domain, fn, spec)
    if isinstance(built, BuildError):
        behavior.warn(str(built))
        return None
    built.pwt = pwt
    built.context = behavior.name
    return built


class ContactBehavior(ContactMixin):
    """Base of the contact behaviors: `$[CONTACT]` in flags expands to the contact's name."""

    def expand_macros(self, text: str) -> str:
        return text.replace("$[CONTACT]", self.contact_name).replace("$[NAME]", self.name)

    def info_vars(self) -> tuple[str, ...]:
        return ("NAV_X", "NAV_Y", "NAV_HEADING", "NAV_SPEED", *self.contact_info_vars())

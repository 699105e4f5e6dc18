"""What MOOS-IvP's `pickpos` prints, computed in Python (`ivpc pickpos`, and the trace's stand-in).

Today's launch scripts take vehicle names, colors, speeds and start positions from pickpos
(`pickpos --amt=2 --vnames > vnames.txt`). This module reproduces its options and output format
(facts from today's `ivp/src/app_pickpos/`, written here from scratch):

* positions from a `--posfile` (random lines), from `--polygon`/`--poly` (random points in convex
  polygons, kept `--buffer` apart, the buffer lowered step by step when they do not fit), or on a
  circle (pickpos ignores the `--circle` values and uses x=10, y=20, radius 50 — reproduced);
* headings (`--hdg=LOW:HIGH`, `--hdg=N`, `--hdg=X,Y,RELBNG`), speeds (`--spd=LOW:HIGH`), names
  (four stock sets, `--vnames=a,b`, `--vix`, `-r`), colors, indices, groups, `--lfile` lines;
* the printed line: `x=..,y=..,heading=..,speed=..,<name>,color=..,<group>` (labels only when a
  position was picked), or `--format=terse`.

pickpos seeds the C library's `rand()` with `time()+pid` before each random pick. Here `seed`
takes that role (default 1), with the same generator (glibc's `random()`), so a run is
deterministic and `seed=S` prints what pickpos prints when its clock and pid add up to S.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

from ivpc.geometry import XYPolygon, parse_polygon
from ivpc.ir.values import Parsed, atof, helm_is_number

# The stock vehicle-name sets (lib_mbutil VQuals: getIndexVName1..4) and colors (getIndexVColor).
_NAMES_1 = (
    "abe ben cal deb eve fin gil hix ike jim kim lou max ned oak pal que ray sam tim ula val wes xiu yen zan "
    "apia baka cary doha evie fahy galt hays iola jing kiev lima mesa nuuk oslo pace quay rome sako troy ubly "
    "vimy waco xane york zahl"
).split()
_NAMES_2 = (
    "avi bee cap dan ebb fay geo ham ivy jan kay lee mel nat ott pat qua ron sid tad umm vik wik xik yee zed "
    "abby bill clem dana eddy fran gabe hans ivan jade kent lacy mary noel olga paul quin rick sage theo uber "
    "vick ward xavi yoel zack"
).split()
_NAMES_3 = (
    "ada bob cam dee ema flo gus hal ira jax kia leo mia noa ora pam qix roy sky tom una van wim xyz yip zip "
    "adel bama chad dash emma fern gary hank isla joan kyle lisa mona nick oral page quip rice seth tony ugly "
    "vice webb xray yara zula"
).split()
_NAMES_4 = (
    "art bud coy doc ell fed guy hip icy jed ken lex may nim oma pig qal rob sue ted unk von wam xoo yap zap "
    "arlo brad chip doug evan ford greg harm ivor jack kurt lane mack nina owen pete quem rosa stan troy ulan "
    "vipp wood xelp yoga zeke"
).split()
NAME_SETS = (_NAMES_1, _NAMES_2, _NAMES_3, _NAMES_4)
STOCK_COLORS = (
    "yellow red dodger_blue green purple orange white dark_green dark_red cyan coral brown bisque white pink "
    "darkslateblue brown burlywood goldenrod ivory khaki lime peru powderblue plum sienna sandybrown navy olive "
    "magenta"
).split()
# Color names MOOS-IvP's color parser knows (lower case, underscores removed), for --colors=.
_COLOR_NAMES = frozenset(
    (
        "black blue red yellow white darkgreen darkolivegreen darkred green macbeige macpurple antiquewhite aqua "
        "aquamarine azure beige bisque blanchedalmond blueviolet brown burlywood cadetblue chartreuse chocolate "
        "coral cornsilk cornflowerblue crimson cyan darkblue darkcyan darkgoldenrod darkgray darkkhaki darkmagenta "
        "darkorange darkorchid darksalmon darkseagreen darkslateblue darkslategray darkturquoise darkviolet "
        "deeppink deepskyblue dimgray dodgerblue firebrick floralwhite forestgreen fuchsia gainsboro ghostwhite "
        "gold goldenrod gray greenyellow hillside honeydew hotpink indianred indigo ivory khaki lavender "
        "lavenderblush lawngreen lemonchiffon lightblue lightcoral lightcyan lightgoldenrod lightgray lightgreen "
        "lightpink vlightpink lightsalmon lightseagreen lightskyblue lightslategray lightsteelblue lightyellow "
        "lime limegreen linen magenta maroon mediumblue mediumprchid mediumseagreen mediumslateblue "
        "mediumspringgreen mediumturquoise mediumvioletred midnightblue mintcream mistyrose moccasin navajowhite "
        "navy oldlace olive olivedrab orange orangered orchid oxfordindigo palegreen paleturquoise palevioletred "
        "papayawhip peachpuff pelegoldenrod peru pink plum powderblue purple rosybrown royalblue saddlebrowm "
        "salmon sandybrown seagreen seashell sienna silver skyblue slateblue slategray snow springgreen steelblue "
        "tan teal thistle tomatao turquoise violet wheat whitesmoke yellowgreen empty off invisible"
    ).split()
    + [f"gr{e}y{n:02d}" for e in "ae" for n in range(5, 100, 5)]
)
_POLY_ALIASES = {"pavlab": "-30,-15:-28,-20:35,5:32,13", "pavdock": "-34,-19:-32,-24:32,5:29,13"}


def glibc_rand(seed: int) -> Iterator[int]:
    """The C library's `rand()` after `srand(seed)` (glibc's additive feedback generator)."""
    seed &= 0xFFFFFFFF
    if seed == 0:
        seed = 1
    state = [seed - (1 << 32) if seed >= 1 << 31 else seed]
    for i in range(1, 31):
        previous = state[i - 1]
        hi = int(previous / 127773)
        lo = previous - hi * 127773
        word = 16807 * lo - 2836 * hi
        state.append(word + 2147483647 if word < 0 else word)
    state += state[:3]
    r = [x & 0xFFFFFFFF for x in state]
    k = 34
    while True:
        value = (r[k - 31] + r[k - 3]) & 0xFFFFFFFF
        r.append(value)
        k += 1
        if k > 344:
            yield value >> 1
            if len(r) > 1024:  # keep the last 34 words only
                r = r[-34:]
                k = 34


def snap(value: float, step: float) -> float:
    """snapToStep: round to the nearest multiple of `step` (halves away from zero)."""
    if step <= 0:
        return value
    scaled = value / step
    return float(int(scaled - 0.5) if scaled < 0 else int(scaled + 0.5)) * step


def compact(value: float, digits: int = 5) -> str:
    """doubleToStringX: `%.<digits>f` with trailing zeros (and point) dropped; never "-0"."""
    text = f"{value:.{digits}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _angle360(degrees: float) -> float:
    folded = math.fmod(degrees, 360.0)
    if folded < 0:
        folded += 360.0
    return 0.0 if folded >= 360.0 else folded


def _angle180(degrees: float) -> float:
    folded = _angle360(degrees)
    return folded - 360.0 if folded > 180.0 else folded


def _project(angle: float, dist: float, x: float, y: float) -> tuple[float, float]:
    radians = math.radians(angle)
    return x + math.sin(radians) * dist, y + math.cos(radians) * dist


def _rel_ang(x0: float, y0: float, x1: float, y1: float) -> float:
    if x0 == x1 and y0 == y1:
        return 0.0
    return _angle360(math.degrees(math.atan2(x1 - x0, y1 - y0)))


def _is_color(text: str) -> bool:
    name = text.strip().lower().replace("_", "")
    if name.startswith("hex:"):
        return True
    if any(c in name for c in ",%$#:"):
        return True
    return name in _COLOR_NAMES


def _read_lines(path: str) -> list[str] | None:
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            return f.read().splitlines()
    except OSError:
        return None


@dataclass
class PickPos:
    """One pickpos run: options set by `set_option`, output by `pick()`."""

    seed: int = 1
    amt: int = 10
    vname_start: int = 0
    buffer: float = 10.0
    point_snap: float = 0.1
    hdg_snap: float = 1.0
    spd_snap: float = 0.1
    output_type: str = "full"
    hdg_type: str = "none"
    hdg: tuple[float, float, float] = (0.0, 0.0, 0.0)
    spd_type: str = "none"
    spd: tuple[float, float] = (0.0, 0.0)
    vnames: bool = False
    colors: bool = False
    indices: bool = False
    reverse_names: bool = False
    circle: bool = False
    headers: bool = False
    verbose: bool = False
    reuse: bool = False
    result_file: str = ""
    group_type: str = "random"
    groups: list[str] = field(default_factory=list)
    name_cache: list[str] = field(default_factory=lambda: list(_NAMES_1))
    color_cache: list[str] = field(default_factory=lambda: list(STOCK_COLORS))
    polygons: list[XYPolygon] = field(default_factory=list)
    file_positions: list[str] = field(default_factory=list)
    file_lines: list[str] = field(default_factory=list)
    arg_summary: str = "pickpos"
    cwd: str = "."
    # the one random stream: pickpos reseeds it before each random pick (srand(time+pid))
    _rand: Iterator[int] = field(default_factory=lambda: glibc_rand(1), repr=False)
    _nearest: list[float] = field(default_factory=list, repr=False)
    _global_nearest: float = -1.0

    # ---- options ----------------------------------------------------------------------------

    def set_option(self, arg: str) -> bool:
        """Apply one command-line argument; False when pickpos would print "Unhandled arg"."""
        handlers: dict[str, Callable[[], bool]] = {
            "--verbose": lambda: self._flag("verbose"),
            "--debug": lambda: True,
            "--multiline": lambda: True,
            "--ml": lambda: True,
            "-ml": lambda: True,
            "--reverse_names": lambda: self._flag("reverse_names"),
            "-r": lambda: self._flag("reverse_names"),
            "--poly=pavlab": lambda: self._polygon(_POLY_ALIASES["pavlab"]),
            "--poly=pavdock": lambda: self._polygon(_POLY_ALIASES["pavdock"]),
            "--group_names_one": lambda: self._names(0),
            "-g1": lambda: self._names(0),
            "--group_names_two": lambda: self._names(1),
            "-g2": lambda: self._names(1),
            "--group_names_three": lambda: self._names(2),
            "-g3": lambda: self._names(2),
            "--group_names_four": lambda: self._names(3),
            "-g4": lambda: self._names(3),
            "--vnames": lambda: self._flag("vnames"),
            "--indices": lambda: self._flag("indices"),
            "--colors": lambda: self._flag("colors"),
            "--reuse": lambda: self._flag("reuse"),
            "--hdrs": lambda: self._flag("headers"),
        }
        if arg in handlers:
            return handlers[arg]()
        prefixed: list[tuple[str, Callable[[str], bool]]] = [
            ("--amt=", self._amt),
            ("--vix=", self._vix),
            ("--posfile=", self._posfile),
            ("--lfile=", self._lfile),
            ("--file=", self._result_file),
            ("--polygon=", self._polygon),
            ("--mitdock=", lambda _: self._polygon("")),
            ("--circle=", self._circle),
            ("--poly=", self._polygon),
            ("--buffer=", lambda v: self._nonneg("buffer", v)),
            ("--maxtries=", self._maxtries),
            ("--hdg=", self._hdg),
            ("--spd=", self._spd),
            ("--format=", self._format),
            ("--hsnap=", lambda v: self._nonneg("hdg_snap", v)),
            ("--ssnap=", lambda v: self._nonneg("spd_snap", v)),
            ("--vnames=", self._vnames),
            ("--colors=", self._colors),
            ("--grps=", self._groups),
            ("--seed=", self._seed),  # ivpc: stands for time()+pid
        ]
        for prefix, handler in prefixed:
            if arg.startswith(prefix):
                return handler(arg[len(prefix):])
        return False

    def _flag(self, name: str) -> bool:
        setattr(self, name, True)
        return True

    def _names(self, index: int) -> bool:
        self.name_cache = list(NAME_SETS[index])
        return True

    def _seed(self, text: str) -> bool:
        if not text.lstrip("-").isdigit():
            return False
        self.seed = int(text)
        return True

    def _amt(self, text: str) -> bool:
        if not helm_is_number(text) or int(atof(text)) <= 0:
            return False
        self.amt = int(atof(text))
        return True

    def _vix(self, text: str) -> bool:
        if not helm_is_number(text) or int(atof(text)) < 0:
            return False
        self.vname_start = int(atof(text))
        return True

    def _maxtries(self, text: str) -> bool:
        # accepted and checked, but pickpos never hands it to its point generator
        return helm_is_number(text) and int(atof(text)) > 0

    def _nonneg(self, name: str, text: str) -> bool:
        if not helm_is_number(text) or atof(text) < 0:
            return False
        setattr(self, name, atof(text))
        return True

    def _format(self, text: str) -> bool:
        if text not in ("full", "terse"):
            return False
        self.output_type = text
        return True

    def _path(self, name: str) -> str:
        return name if os.path.isabs(name) else os.path.join(self.cwd, name)

    def _posfile(self, name: str) -> bool:
        lines = _read_lines(self._path(name))
        if lines is None:
            return False
        for line in lines:
            ok, x_set, y_set = True, False, False
            for pair in line.split(","):
                param, _, value = pair.partition("=")
                param, value = param.strip(), value.strip()
                if param == "x":
                    x_set = x_set or helm_is_number(value)
                elif param == "y":
                    y_set = y_set or helm_is_number(value)
                elif param == "hdg":
                    ok = ok and helm_is_number(value)
                else:
                    ok = False
            if ok and x_set and y_set:
                self.file_positions.append(line)
        return True

    def _lfile(self, name: str) -> bool:
        lines = _read_lines(self._path(name))
        if lines is None:
            return False
        self.file_lines += [s.strip() for s in lines if s.strip() and not s.strip().startswith("//")]
        return True

    def _result_file(self, name: str) -> bool:
        self.result_file = name
        return True

    def _polygon(self, spec: str) -> bool:
        parsed = parse_polygon(spec)
        if not isinstance(parsed, Parsed):
            return False
        self.polygons.append(parsed.value)
        return True

    def _circle(self, spec: str) -> bool:
        spec = spec.strip()
        if len(spec) >= 2 and spec[0] == spec[-1] == '"':
            spec = spec[1:-1]
        seen = set()
        for part in spec.split(","):
            param, _, value = part.partition("=")
            if param.strip() not in ("x", "y", "rad") or not helm_is_number(value.strip()):
                return False
            seen.add(param.strip())
        if seen != {"x", "y", "rad"}:
            return False
        self.circle = True
        return True

    @staticmethod
    def _range(text: str, low_limit: float, high_limit: float) -> tuple[float, float] | None:
        """`N` or `LOW:HIGH` within the limits (pickpos's --hdg/--spd ranges); None if invalid."""
        parts = text.split(":") if ":" in text else [text, text]
        if len(parts) != 2 or not all(helm_is_number(p) for p in parts):
            return None
        low, high = atof(parts[0]), atof(parts[1])
        if not (low_limit <= low < high_limit and low_limit <= high < high_limit) or low > high:
            return None
        return low, high

    def _hdg(self, text: str) -> bool:
        if helm_is_number(text) or ":" in text:
            picked = self._range(text, -180, 360)
            if picked is None:
                return False
            self.hdg_type, self.hdg = "rand", (picked[0], picked[1], 0.0)
            return True
        if "," in text:
            parts = text.split(",")
            if len(parts) != 3 or not all(helm_is_number(p) for p in parts):
                return False
            x, y, relbng = (atof(p) for p in parts)
            if not -180 <= relbng < 360:
                return False
            self.hdg_type, self.hdg = "rbng", (x, y, relbng)
        return True

    def _spd(self, text: str) -> bool:
        if helm_is_number(text) or ":" in text:
            picked = self._range(text, 0, math.inf)
            if picked is None:
                return False
            self.spd_type, self.spd = "rand", picked
        return True

    def _vnames(self, text: str) -> bool:
        self.vnames = True
        if text == "herons":
            text = "abe,ben,cal,deb,eve,fin,max,ned,oak,pal"
        names = [n.strip() for n in text.split(",")] if text else []
        if any(any(c.isspace() or c in '*")($' for c in n) for n in names):
            return False
        for i, name in enumerate(names[: len(self.name_cache)]):
            self.name_cache[i] = name
        return True

    def _colors(self, text: str) -> bool:
        self.colors = True
        colors = [c.strip() for c in text.split(",")] if text else []
        if not all(_is_color(c) for c in colors):
            return False
        for i, color in enumerate(colors[: len(self.color_cache)]):
            self.color_cache[i] = color
        return True

    def _groups(self, text: str) -> bool:
        if text.endswith(":alt"):
            text = text[: text.rindex(":")]
            self.group_type = "alternating"
        self.groups += text.split(",") if text else []
        return True

    # ---- picking ------------------------------------------------------------------------------

    def _srand(self) -> None:
        self._rand = glibc_rand(self.seed)

    def _next(self) -> int:
        return next(self._rand)

    def pick(self) -> tuple[list[str], int]:
        """(lines printed on stdout, exit status). With `result_file`, the choices go to that file."""
        out: list[str] = []
        if self.verbose:
            out.append(f"Generating {self.amt} positions")
        positions: list[str] = []
        if self.file_positions:
            picked = self._pick_from(self.file_positions, "positions", out)
            if picked is None:
                return out, 1
            positions = picked
        elif self.file_lines:
            lines = self._pick_from(self.file_lines, "lines", out)
            if lines is None:
                return out, 1
            return out + self._finish(out, [], [], [], [], [], [], lines), 0
        elif self.polygons:
            points = self._pick_in_polygons()
            if len(points) != self.amt:
                out.append(f"Unable to squeeze {self.amt} pts in given region.")
                out.append(f"Wanted: {self.amt}, Found: {len(points)}")
                return out, 2
            positions = [f"x={compact(x, 2)},y={compact(y, 2)}" for x, y in points]
            self._nearest = [
                min((math.dist(p, q) for j, q in enumerate(points) if j != i), default=-1.0)
                for i, p in enumerate(points)
            ]
            self._global_nearest = min(self._nearest, default=-1.0)
        elif self.circle:
            positions = self._pick_on_circle()
            self._nearest = [0.0] * len(positions)
        headings = self._pick_headings(positions, out)
        if headings is None:
            return out, 1
        speeds = self._pick_speeds()
        names = self._pick_names()
        colors = [self.color_cache[i % len(self.color_cache)] for i in range(self.amt)] if self.colors else []
        indices = list(range(self.vname_start, self.vname_start + self.amt)) if self.indices else []
        groups = self._pick_groups()
        if self.headers:
            out += ["# Values chosen by the pickpos utility", f"# {self.arg_summary}"]
        if self.verbose:
            if self.hdg_type != "none":
                out += [f"heading type: {self.hdg_type}"] + [
                    f"  heading val{i + 1}: {_g(v)}" for i, v in enumerate(self.hdg)
                ]
            if self.spd_type != "none":
                out += [f"speed type: {self.spd_type}"] + [f"  speed val{i + 1}: {_g(v)}" for i, v in enumerate(self.spd)]
        return out + self._finish(out, positions, headings, speeds, names, colors, groups, [], indices), 0

    def _pick_from(self, choices: list[str], what: str, out: list[str]) -> list[str] | None:
        if self.amt > len(choices):
            out.append(f"Cannot pick {self.amt} {what}.")
            out.append(f"File(s) only had {len(choices)} lines.")
            return None
        self._srand()
        taken = [False] * len(choices)
        picked = []
        for _ in range(self.amt):
            start = self._next() % len(choices)
            while True:
                free = next((i for i in range(start, len(choices)) if not taken[i]), None)
                if free is not None:
                    taken[free] = True
                    picked.append(choices[free])
                    break
                start = 0
        return picked

    def _pick_in_polygons(self) -> list[tuple[float, float]]:
        self._srand()
        polys = self.polygons
        xs = [v[0] for p in polys for v in p.vertices]
        ys = [v[1] for p in polys for v in p.vertices]
        min_x, max_x, min_y, max_y = min(xs), max(xs), min(ys), max(ys)
        tries = 5000  # the point generator's own limit (pickpos's --maxtries never reaches it)

        def inside(x: float, y: float) -> bool:
            return any(p.contains(x, y) for p in polys)

        def random_point() -> tuple[float, float] | None:
            if max_x - min_x <= 0 or max_y - min_y <= 0:
                return None
            for _ in range(tries):
                px = (self._next() % 10000) / 10000
                py = (self._next() % 10000) / 10000
                x = snap(min_x + px * (max_x - min_x), self.point_snap)
                y = snap(min_y + py * (max_y - min_y), self.point_snap)
                if inside(x, y):
                    return x, y
            first = polys[0].vertices  # the centre of the first polygon's bounding box
            return ((min(v[0] for v in first) + max(v[0] for v in first)) / 2,
                    (min(v[1] for v in first) + max(v[1] for v in first)) / 2)

        def fill(buffer: float) -> list[tuple[float, float]] | None:
            points: list[tuple[float, float]] = []
            for _ in range(self.amt):
                for _ in range(tries):
                    point = random_point()
                    if point is None:
                        return None
                    if all(math.dist(point, q) >= buffer for q in points):
                        points.append(point)
                        break
                else:
                    return None
            return points

        buffer = self.buffer
        factor = 1.0
        while factor > 0:  # flexible buffer: shrink it (compounding) until every point fits
            buffer *= factor
            points = fill(buffer)
            if points is not None:
                return points
            factor -= 0.01
        return []

    def _pick_on_circle(self) -> list[str]:
        # pickpos draws from rand() unseeded here (glibc's default seed 1) around a fixed circle
        generator = glibc_rand(1)
        delta = 360.0 / self.amt
        start = (next(generator) % 3600) / 100.0
        out = []
        for i in range(self.amt):
            x, y = _project(_angle360(start + i * delta), 50.0, 10.0, 20.0)
            out.append(f"x={compact(x, 2)},y={compact(y, 2)}")
        return out

    def _pick_headings(self, positions: list[str], out: list[str]) -> list[float] | None:
        if self.hdg_type == "none":
            return []
        self._srand()
        if self.hdg_type == "rbng" and len(positions) != self.amt:
            out.append("The rel_bng heading pick mode can only be use while alsopicking positions. Exiting now.")
            return None
        low, high, relbng = self.hdg
        headings: list[float] = []
        if self.hdg_type == "rand":
            span = high - low
            for _ in range(self.amt):
                headings.append(low if span == 0 else low + (self._next() % int(100 * span)) / 100)
        else:
            for position in positions:
                fields = dict(p.partition("=")[::2] for p in position.split(","))
                heading = 0.0
                if fields.get("x", "") and fields.get("y", ""):
                    angle = _rel_ang(atof(fields["x"]), atof(fields["y"]), low, high)
                    heading = _angle180(angle - relbng)
                headings.append(heading)
        return headings

    def _pick_speeds(self) -> list[float]:
        if self.spd_type == "none":
            return []
        self._srand()
        low, high = self.spd
        span = high - low
        return [low if span == 0 else low + (self._next() % int(10000 * span)) / 10000 for _ in range(self.amt)]

    def _pick_names(self) -> list[str]:
        cache = self.name_cache
        names = []
        for i in range(self.vname_start, self.vname_start + self.amt):
            index = (len(cache) - 1) - i if self.reverse_names else i % len(cache)
            names.append(cache[index] if 0 <= index < len(cache) else cache[index % len(cache)])
        return names

    def _pick_groups(self) -> list[str]:
        if not self.groups:
            return []
        if self.group_type == "alternating":
            return [self.groups[i % len(self.groups)] for i in range(self.amt)]
        self._srand()
        return [self.groups[self._next() % len(self.groups)] for _ in range(self.amt)]

    def _finish(
        self,
        out: list[str],
        positions: list[str],
        headings: list[float],
        speeds: list[float],
        names: list[str],
        colors: list[str],
        groups: list[str],
        lines: list[str],
        indices: list[int] | None = None,
    ) -> list[str]:
        """printChoices: the lines, to stdout (returned) or to the result file."""
        if self.reuse and self.result_file and os.path.isfile(self._path(self.result_file)):
            return []
        if indices:
            return [str(i) for i in indices]
        if lines:
            return lines
        count = max(len(positions), len(headings), len(speeds), len(names), len(groups))
        result: list[str] = []
        for i in range(count):
            line = positions[i] if i < len(positions) else ""
            labelled = i < len(positions)
            if self.hdg_type != "none" and i < len(headings):
                line += ("," if line else "") + ("heading=" if labelled else "")
                line += compact(snap(_angle360(headings[i]), self.hdg_snap), 3)
            if self.spd_type != "none" and i < len(speeds):
                line += ("," if line else "") + ("speed=" if labelled else "")
                line += compact(snap(speeds[i], self.spd_snap), 5)
            if self.vnames and i < len(names):
                line += ("," if line else "") + names[i]
            if self.colors and i < len(colors):
                line += ("," if line else "") + ("color=" if labelled else "") + colors[i]
            if groups and i < len(groups):
                line += ("," if line else "") + groups[i]
            if self.output_type == "terse":
                for label in ("x=", "y=", "heading=", "speed=", "color="):
                    line = line.replace(label, "")
            result.append(line)
        if self.result_file:
            try:
                with open(self._path(self.result_file), "w", encoding="utf-8") as f:
                    f.write("".join(line + "\n" for line in result))
            except OSError:
                return [f"Unable to open file: {self.result_file}"]
            return []
        if self.verbose:
            result = [
                line + (f"   nearest={self._nearest[i]:.2f}" if i < len(self._nearest) else "")
                for i, line in enumerate(result)
            ]
            result.append(f"Global nearest = {compact(self._global_nearest, 2)}")
        return result


def _g(value: float) -> str:
    """C++ `cout << double` (6 significant digits, %g)."""
    return f"{value:g}"


def pickpos(argv: list[str], seed: int = 1, cwd: str = ".") -> tuple[list[str], int]:
    """Run pickpos with `argv` (the arguments after the program name): (stdout lines, exit status).
    An argument pickpos does not handle prints `Unhandled arg: ARG` and exits 1, as pickpos does."""
    picker = PickPos(seed=seed, cwd=cwd, arg_summary=" ".join(["pickpos", *argv]))
    for arg in argv:
        if not picker.set_option(arg):
            return [f"Unhandled arg: {arg}"], 1
    return picker.pick()

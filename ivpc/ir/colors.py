"""Colour names and specs as today's MOOS-IvP reads them (lib_mbutil `isColor`).

A colour is a name from the list below (any case, `_` ignored; `black`, `empty`, `off` and
`invisible` are colours too), `hex:RR,GG,BB`, or three numbers in [0, 1] separated by `,` `%` `$`
`#` or `:`. A spec that reads as black (all zero) other than the word `black` is not a colour. The
names are today's list, misspellings included (`tomatao`, `saddlebrowm`, `pelegoldenrod`,
`mediumprchid`): `tomato` is not a colour to the helm.
"""

from __future__ import annotations

import re

from ivpc.ir.condition import atof, is_number

COLOR_NAMES: frozenset[str] = frozenset("""
    antiquewhite aqua aquamarine azure beige bisque black blanchedalmond blue blueviolet brown
    burlywood cadetblue chartreuse chocolate coral cornflowerblue cornsilk crimson cyan darkblue
    darkcyan darkgoldenrod darkgray darkgreen darkkhaki darkmagenta darkolivegreen darkorange
    darkorchid darkred darksalmon darkseagreen darkslateblue darkslategray darkturquoise darkviolet
    deeppink deepskyblue dimgray dodgerblue firebrick floralwhite forestgreen fuchsia gainsboro
    ghostwhite gold goldenrod gray gray05 gray10 gray15 gray20 gray25 gray30 gray35 gray40 gray45
    gray50 gray55 gray60 gray65 gray70 gray75 gray80 gray85 gray90 gray95 green greenyellow grey05
    grey10 grey15 grey20 grey25 grey30 grey35 grey40 grey45 grey50 grey55 grey60 grey65 grey70
    grey75 grey80 grey85 grey90 grey95 hillside honeydew hotpink indianred indigo ivory khaki
    lavender lavenderblush lawngreen lemonchiffon lightblue lightcoral lightcyan lightgoldenrod
    lightgray lightgreen lightpink lightsalmon lightseagreen lightskyblue lightslategray
    lightsteelblue lightyellow lime limegreen linen macbeige macpurple magenta maroon mediumblue
    mediumprchid mediumseagreen mediumslateblue mediumspringgreen mediumturquoise mediumvioletred
    midnightblue mintcream mistyrose moccasin navajowhite navy oldlace olive olivedrab orange
    orangered orchid oxfordindigo palegreen paleturquoise palevioletred papayawhip peachpuff
    pelegoldenrod peru pink plum powderblue purple red rosybrown royalblue saddlebrowm salmon
    sandybrown seagreen seashell sienna silver skyblue slateblue slategray snow springgreen
    steelblue tan teal thistle tomatao turquoise violet vlightpink wheat white whitesmoke yellow
    yellowgreen
""".split())

_HEX_RE = re.compile(r"[0-9a-f]{2},[0-9a-f]{2},[0-9a-f]{2}")


def _hex_nonzero(text: str) -> bool:
    body = text.lower().replace("hex:", "").replace("hex,", "").replace("\t", " ").replace(" ", "")
    return bool(_HEX_RE.fullmatch(body)) and any(int(part, 16) for part in body.split(","))


def _decimal_nonzero(text: str) -> bool:
    sep = next(c for c in ",%$#:" if c in text)
    parts = [p.strip(" \t\r\n") for p in text.split(sep)]
    if parts and parts[-1] == "":
        parts.pop()
    return len(parts) == 3 and all(is_number(p) for p in parts) and any(atof(p) > 0 for p in parts)


def is_color(text: str) -> bool:
    """Whether today's MOOS-IvP reads `text` as a colour."""
    lowered = text.lower()
    if lowered in ("black", "empty", "off", "invisible"):
        return True
    if text.startswith("hex:"):
        return _hex_nonzero(text)
    if any(c in text for c in ",%$#:"):
        return _decimal_nonzero(text)
    name = lowered.strip(" \t\r\n").replace("_", "")
    return name in COLOR_NAMES and name != "black"

"""The parameters every contact behavior takes (today's IvPContactBehavior::setParam; seed-behaviors.md
§11.1, Table 16): the manual's contact behaviors (`ivpc.schemas.behaviors`) and today's
(`ivpc.schemas.bhv`) share them.
"""

from __future__ import annotations

from ivpc.schemas import ParamSpec
from ivpc.schemas.kinds import HelmCustom, HelmFlag, HelmText, PolygonKind, parse_bearing_lines, parse_decay
from ivpc.schemas.readers import SETBOOL, TRUEFALSE, anynum, nonneg

P = ParamSpec

_NAME_LIST = HelmText(what="comma-separated names (any case)", empty="ok", white="ok")
CONTACT: tuple[ParamSpec, ...] = (
    P("contact", HelmText(what="contact name", empty="warn", white="ok", warn_why="the behavior has no contact"),
      "Name of the contact, as in NODE_REPORT NAME.", "L5570-5588"),
    P("extrapolate", SETBOOL, "Extrapolate the contact's position from its last report.", "L5589-5592",
      default="true"),
    P("decay", HelmCustom(parse_decay, "`start,end` (0 <= start <= end)",
                          "refuses anything but two plain numbers with 0 <= start <= end (one number is refused)"),
      "Seconds after the last report at which extrapolation speed starts to fall, and reaches 0.",
      "L5593-5606", default="0,0"),
    P("decay_end", anynum("s"), "End of the extrapolation decay (today's helm; its source marks it deprecated).", ""),
    P("on_no_contact_ok", SETBOOL, "If false, a missing contact is an error (all-stop).", "L5607-5615",
      default="true"),
    P("time_on_leg", nonneg("s"), "Leg length of the CPA calculation.", "L5616-5625", default="60"),
    P("bearing_lines", HelmCustom(parse_bearing_lines, "`colour:threshold, ...` or `info:range|relevance`",
                                  "always accepted; ignores components that are not `colour:number` (a warning)"),
      "Turns on the rendered bearing line and its colours.", "L5722, L11445",
      aliases=("bearing_line_config",), repeatable=True),
    P("bearing_line_show", SETBOOL, "Show the bearing line (today's helm).", ""),
    P("bearing_line_label_show", SETBOOL, "Show the bearing-line label (today's helm).", ""),
    P("match_region", PolygonKind(), "Only contacts inside this convex region count (today's helm).", "",
      repeatable=True),
    P("ignore_region", PolygonKind(), "Contacts inside this convex region are ignored (today's helm).", "",
      repeatable=True),
    *(P(f"{side}_{what}", _NAME_LIST, f"Contact filter on the {what} (today's helm).", "", repeatable=True,
        helm=f"refuses a name already given to `{'ignore' if side == 'match' else 'match'}_{what}` (not checked by "
             f"ivpc)")
      for side in ("match", "ignore") for what in ("name", "group", "type")),
    P("strict_ignore", SETBOOL, "Contact filter strictness (today's helm).", ""),
    *(P(f"exit_on_filter_{what}", SETBOOL, f"Complete when the contact's {what} filter fails (today's helm).", "")
      for what in ("group", "region", "vtype")),
    P("post_per_contact_info", SETBOOL, "Post per-contact status (today's helm).", ""),
    P("cnflag", HelmFlag(contact=True), "Flag posted on contact events, e.g. CPA (today's helm).", "",
      repeatable=True),
    P("use_plat_model", TRUEFALSE, "Use the platform-model CPA engine (today's helm).", ""),
)

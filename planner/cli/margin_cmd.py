"""``mcdpr margin``: capacity margin at one configuration; ``mcdpr workspace``: a
wrench-feasible workspace map."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from planner.atomic import write_text_atomic
from planner.cli.tda_cmd import add_configuration_arguments, configuration_from_args
from planner.errors import InputError
from planner.formats import MARGIN_RESULT, WORKSPACE
from planner.model.config import Configuration, parse_bases, parse_numbers
from planner.model.loader import load_robot

# the wrench modules are imported where they are used (see tda_cmd)


def register(sub) -> None:
    p = sub.add_parser("margin", help="capacity margin at a configuration",
                       description="Capacity margin mu of the required wrench set (default: the static "
                       "weight of platform plus payload; --rws-box adds a box of half-widths around it) "
                       "with base tipping and sliding, the binding facet's constraints, and the "
                       "cable-limits-only margin for comparison.")
    add_configuration_arguments(p)
    p.add_argument("--rws-box", metavar="DFX,DFY,DFZ,DMX,DMY,DMZ",
                   help="half-widths of a box around the required wrench [N, N m]; the platform model's components are used")
    p.add_argument("--method", choices=["hsm", "hull"], default="hsm", help="hyperplane shifting (default) or Qhull hull (reference)")
    p.add_argument("--twist", metavar="V1,V2,...",
                   help="required platform twist (the platform model's components: linear velocity "
                   "[m/s] then angular [rad/s]); adds the twist margin nu with the bases moving")
    p.add_argument("--twist-box", metavar="H1,H2,...", help="half-widths of a box around --twist")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run_margin)

    w = sub.add_parser("workspace", help="wrench-feasible workspace map (PNG)",
                       description="Capacity margin over a grid of platform poses for one base layout; "
                       "the region lost to base tipping or sliding is shown in grey.")
    w.add_argument("robot", help="robot file (TOML) or a shipped robot name")
    w.add_argument("--bases", required=True, metavar="X,Y,YAW;...", help="one pose per base, in file order")
    w.add_argument("--grid", required=True, metavar="A=START:STOP:N,B=START:STOP:N",
                   help="two platform coordinates to vary, e.g. x=-1.5:1.5:100,y=-1.5:1.5:100")
    w.add_argument("--platform", metavar="POSE", help="the other platform coordinates (a full pose; grid values replace theirs)")
    w.add_argument("--payload", metavar="KG", help="carried payload [kg] (default 0)")
    w.add_argument("--rws-box", metavar="DFX,DFY,DFZ,DMX,DMY,DMZ", help="half-widths of a box around the required wrench")
    w.add_argument("--out", required=True, metavar="FILE.png", help="output figure (a .json of the margins is written beside it)")
    w.set_defaults(func=run_workspace)


def _box(text: str | None) -> np.ndarray | None:
    return None if text is None else np.array(parse_numbers(text, "--rws-box", 6, nonnegative=True))


#: what older versions wrote instead of a format field (their maps may be replaced too)
LEGACY_WORKSPACE_KIND = "mcdpr workspace map"


def _is_workspace_json(path: Path) -> bool:
    """Whether ``path`` is a workspace map this command wrote (format ``mcdpr-workspace``,
    any version; older ones carry ``kind`` or just the same keys), which a re-run may
    replace."""
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return False
    return WORKSPACE.matches(doc) or (isinstance(doc, dict) and "format" not in doc and (
        doc.get("kind") == LEGACY_WORKSPACE_KIND or {"robot", "axes", "values", "margin", "margin_cdpr"} <= set(doc)))


def workspace_document(ws, payload: float, rws_box) -> dict:
    """The JSON beside a workspace figure (format ``mcdpr-workspace``; fields:
    docs/formats.md, "Workspace maps")."""
    return {**WORKSPACE.stamp(), "robot": ws.robot.name, "platform_model": ws.robot.platform.model.name,
            "bases": ws.bases.tolist(), "template": ws.template.tolist(), "payload": float(payload),
            "rws_box": None if rws_box is None else [float(v) for v in rws_box],
            "axes": list(ws.axes), "values": [v.tolist() for v in ws.values],
            "margin": _finite_or_null(ws.margin), "margin_cdpr": _finite_or_null(ws.margin_cdpr)}


def _finite_or_null(a) -> list:
    """Nested lists of ``a`` with any non-finite value as None (JSON null)."""
    a = np.asarray(a, dtype=float)
    return np.where(np.isfinite(a), a, None).tolist() if not np.all(np.isfinite(a)) else a.tolist()


def run_margin(args) -> int:
    from planner.wrench import capacity_margin, required_wrench_set

    robot, config, payload, wrench = configuration_from_args(args)
    rws = required_wrench_set(robot, config, payload, _box(args.rws_box), wrench)
    res = capacity_margin(robot, config, rws, method=args.method)
    nu = nu_fixed = None
    if args.twist_box is not None and args.twist is None:
        raise InputError("--twist-box", "", "needs --twist")
    if args.twist is not None:
        from planner.kinematics import required_twist_set, twist_margin

        n = robot.n
        box = None if args.twist_box is None else parse_numbers(args.twist_box, "--twist-box", n, nonnegative=True)
        rts = required_twist_set(parse_numbers(args.twist, "--twist", n), box)
        nu = twist_margin(robot, config, rts, moving_bases=True)
        nu_fixed = twist_margin(robot, config, rts, moving_bases=False)
    if args.json:
        print(json.dumps({
            **MARGIN_RESULT.stamp(), "robot": robot.name, "margin": res.margin, "margin_cdpr": res.margin_cdpr,
            "binding": ", ".join(res.binding), "binding_constraints": list(res.binding),
            "binding_cdpr": list(res.binding_cdpr),
            "binding_normal": None if res.normal is None else res.normal.tolist(),
            "wrench_components": list(robot.platform.model.wrench_names),
            "rws_vertices": rws.tolist(), "method": args.method, "payload": payload,
            "twist_margin": None if nu is None else nu.margin,
            "twist_margin_fixed_bases": None if nu_fixed is None else nu_fixed.margin,
            "twist_binding": None if nu is None else list(nu.binding),
        }, indent=2))
        return 0
    inside = "inside" if res.margin > 0 else "NOT inside"
    print(f"{robot.name}: required wrench set ({len(rws)} vertices) is {inside} the available wrench set")
    print(f"  capacity margin mu       {res.margin:12.6f}   binding: {', '.join(res.binding) or '-'}")
    print(f"  cable limits only (CDPR) {res.margin_cdpr:12.6f}   binding: {', '.join(res.binding_cdpr) or '-'}")
    print(f"  cost of base stability   {res.margin_cdpr - res.margin:12.6f}")
    if nu is not None:
        print(f"  twist margin nu (bases moving) {nu.margin:12.6f}   binding: {', '.join(nu.binding) or '-'}")
        print(f"  twist margin nu (bases fixed)  {nu_fixed.margin:12.6f}   binding: {', '.join(nu_fixed.binding) or '-'}")
    return 0


def run_workspace(args) -> int:
    from planner.viz.workspace import plot_workspace
    from planner.wrench.workspace import parse_grid, workspace_map

    robot = load_robot(args.robot)
    bases = parse_bases(args.bases)
    grid = parse_grid(robot, args.grid)
    n = len(robot.platform.model.pose_coords)
    template = parse_numbers(args.platform, "--platform", n) if args.platform else [0.0] * n
    payload = parse_numbers(args.payload, "--payload", 1)[0] if args.payload else 0.0
    if payload < 0:
        raise InputError("--payload", "", f"must be >= 0 kg, got {payload}")
    if not str(args.out).lower().endswith(".png"):
        raise InputError("--out", "", f"expected a .png file name, got {args.out!r}")
    Configuration.of(robot, template, bases, source="command line")
    side = str(args.out)[:-4] + ".json"
    if Path(side).exists() and not _is_workspace_json(Path(side)):
        raise InputError("--out", "", f"{side} (written next to the figure) exists and is not a workspace map: "
                         "choose another --out")
    t0 = time.perf_counter()
    ws = workspace_map(robot, bases, template, grid, payload, _box(args.rws_box))
    dt = time.perf_counter() - t0
    plot_workspace(ws, args.out)
    write_text_atomic(side, json.dumps(workspace_document(ws, payload, _box(args.rws_box))))
    print(f"{robot.name}: {ws.margin.size} poses in {dt:.2f} s; MCDPR feasible {int(ws.feasible.sum())}, "
          f"lost to tipping/sliding {int(ws.lost_to_bases.sum())}; wrote {args.out} and {side}")
    return 0

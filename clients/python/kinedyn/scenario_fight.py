"""`kinedyn scenario fight`: the two-figure experiment of dissertation 3.6 (Figures 3.6, 3.7).

Two characters face each other DISTANCE metres apart (pelvis to pelvis); the one on the right
plays a punch (`--punch`, default `lunge_punch`: the pelvis drives into a punch to the body; the
arm-only `jab` and `punch` never move the struck figure into eqs. 3.6/3.9, see docs/reactions.md)
at the one on the left, which stands still.  The punch reaches the left figure through the
collision stage only (no scripted impulse); the left figure's dynamic control reacts, and its
reaction generator (3.5) may start a protective step or a fall.  As in the dissertation ("we used
the same punch action for all animations and changed the initial positions"), the distance
decides where and how fast the fist lands: with `lunge_punch` dynamic control only at 0.61–0.635 m,
a fall at 0.64–0.70 m, a protective step at 0.705–0.73 m (the default 0.72 m), dynamic control only
from 0.735 m (docs/reactions.md, "Session 9").  The figures run with the same per-character step as the server's world (synthesizer,
tracking and dynamic control, simulator, reaction generator, collisions).

DIR/metrics.json: `outcome` (`dynamic_control_only`, `protective_step` or `fall`: the left
figure's reactions over the run, a fall counting before a step, so a protective step that ends in
a fall is a `fall`), `events` (tick, character, kind, detail), `max_root_speed` and
`max_root_accel` of the left figure (m/s, m/s², the quantities of eqs. 3.6 and 3.9), the
collision impulse the punch gave it (`collision_impulse_ns`: every tick of every contact;
`first_contact_impulse_ns`: the contacts' first ticks only), and `min_zmp_margin_m`, its least
ZMP margin inside the support polygon (negative: outside).  DIR/strip.png: the frames side by side, the target
motion in orange under the generated one in white.
"""

from __future__ import annotations

import math
import pathlib

from kinedyn import jsonout
from kinedyn.cli import CliError
from kinedyn.paths import DEFAULT_MODEL
from kinedyn.world_scene import run_world_scene

LEFT, RIGHT = 0, 1
NAMES = {LEFT: "left", RIGHT: "right"}
REACTION_EVENTS = {"reaction_started", "fell", "recovered", "reaction_rejected"}


def fight_figures(distance: float, punch: str) -> list:
    """The left figure at the origin facing +Z, the right one DISTANCE ahead of it facing it."""
    return [
        {"first": "still", "position": [0.0, 0.0, 0.0], "heading": 0.0},
        {"first": punch, "position": [0.0, 0.0, distance], "heading": math.pi},
    ]


DEFAULT_PUNCH = "lunge_punch"
DEFAULT_DISTANCE = 0.72


def run_fight(distance=DEFAULT_DISTANCE, punch=DEFAULT_PUNCH, frames=90, world_options=None):
    from kinedyn import core

    if not math.isfinite(distance) or distance <= 0:
        raise CliError(f"--distance must be a finite number > 0 m (got {distance})")
    if frames < 1:
        raise CliError(f"--frames must be >= 1 (got {frames})")
    model = core.Model.load(str(DEFAULT_MODEL))
    run = run_world_scene(fight_figures(distance, punch), frames, world_options=world_options)
    return model, run


def outcome_of(events, figure=LEFT) -> str:
    """The figure's outcome from its reaction_started events: `fall` if it fell at any point (also
    after a protective step), else `protective_step` if it stepped, else `dynamic_control_only`."""
    kinds = [
        e["detail"].split()[0] for e in events if e["figure"] == figure and e["kind"] == "reaction_started"
    ]
    if "fall" in kinds:
        return "fall"
    if "protective_step" in kinds:
        return "protective_step"
    return "dynamic_control_only"


def fight_metrics(run, distance: float, punch: str) -> dict:
    left = [f[LEFT] for f in run["frames"]]
    events = []
    for e in run["events"]:
        if e["kind"] in ("collision", "impulse"):
            continue
        character = NAMES.get(e["figure"], str(e["figure"]))
        events.append({"tick": e["frame"], "character": character, "kind": e["kind"], "detail": e["detail"]})
    hits = [e for e in run["events"] if e["kind"] == "collision" and e["figure"] == LEFT]
    first_hit = min((e["frame"] for e in hits), default=None)
    margins = [f["zmp_margin"] for f in left if math.isfinite(f["zmp_margin"])]
    return {
        "distance_m": distance,
        "punch": punch,
        "frames": len(left),
        "outcome": outcome_of(run["events"]),
        "events": events,
        "max_root_speed": float(max(f["root_speed"] for f in left)),
        "max_root_accel": float(max(f["root_acceleration"] for f in left)),
        "first_hit_tick": first_hit,
        # Every tick of every contact with the other figure (a fist held on the chest pushes
        # on); the COLLISION events carry only each contact's first tick.
        "collision_impulse_ns": float(left[-1]["figure_contact_impulse_ns"]) if left else 0.0,
        "first_contact_impulse_ns": float(sum(e["value"] for e in hits)),
        # The left figure's least ZMP margin inside its support polygon (m, < 0: outside, the
        # simulator tips it about the MMP, 2.3.3).
        "min_zmp_margin_m": float(min(margins)) if margins else None,
        "right_outcome": outcome_of(run["events"], RIGHT),
    }


def _state(core, model, d):
    s = core.BodyState(model)
    s.root_position = d["root_position"]
    s.root_orientation = d["root_orientation"]
    s.q = d["q"]
    return s


def fight_strip(model, run, path, every=6, first=0, count=12):
    from kinedyn import core, render

    frames = []
    for i in range(first, min(len(run["frames"]), first + every * count), every):
        figs = []
        for d in run["frames"][i]:
            want = core.forward_kinematics(model, _state(core, model, d["desired"]))
            ghost = render.figure_from_kinematics(model, want, color=render.ORANGE)
            ghost.radii = ghost.radii * 0.5
            figs.append(ghost)
        for d in run["frames"][i]:
            figs.append(
                render.figure_from_kinematics(model, core.forward_kinematics(model, _state(core, model, d)))
            )
        frames.append(render.Frame(figs, label=f"{i + 1:02d}"))
    render.render_strip(
        frames,
        path,
        camera=render.Camera(azimuth_deg=-80, elevation_deg=8),
        panel_size=(220, 300),
        follow=True,
    )


def cmd_fight(args):
    out = pathlib.Path(args.out)
    model, run = run_fight(args.distance, args.punch, args.frames)
    metrics = fight_metrics(run, args.distance, args.punch)
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(jsonout.dumps(metrics, indent=1) + "\n")
    first = max(0, (metrics["first_hit_tick"] or 0) - 6)
    fight_strip(model, run, out / "strip.png", first=first)
    print(
        f"fight: distance {args.distance:g} m, {args.punch}: outcome {metrics['outcome']}, "
        f"max root speed {metrics['max_root_speed']:.2f} m/s, accel {metrics['max_root_accel']:.1f} m/s², "
        f"hit {metrics['collision_impulse_ns']:.1f} N·s"
    )
    print(f"wrote {out / 'metrics.json'} and {out / 'strip.png'}")
    return 0


def register(ssub):
    p = ssub.add_parser("fight", help="two figures, the right one punches the left (3.6, Figures 3.6-3.7)")
    p.add_argument(
        "--distance", type=float, default=DEFAULT_DISTANCE, help="pelvis-to-pelvis distance, m (default 0.72)"
    )
    p.add_argument(
        "--punch", default=DEFAULT_PUNCH, help="the action the right figure plays (default lunge_punch)"
    )
    p.add_argument("--frames", type=int, default=90, help="frames to run at 30 Hz")
    p.add_argument("--out", required=True, help="output directory (metrics.json, strip.png)")
    p.set_defaults(func=cmd_fight)

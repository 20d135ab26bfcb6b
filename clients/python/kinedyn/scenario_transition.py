"""`kinedyn scenario transition`: motion transition after a reaction (dissertation 3.6,
Figures 3.8 and 3.9).

One character plays still → step forward → still → kick, each requested after the current
one with the transition type of `--mode` (`blend`, 3.4.2, or `connect`, 3.4.3).  During the
step an impulse pushes it back (`--impulse`, on the pelvis, while both feet are down), so
that its reaction generator starts a protective step back (3.5.1) and the step's terminal
posture is not the one the next actions start from: the synthesizer must still continue into
the kick.

DIR/metrics.json: `foot_slide_cm` (the largest drift of a supporting foot while it supports,
goal < 1), `max_joint_velocity_jump_deg_s` (the largest change of a joint's target rate from
one frame to the next at a transition), `rejected` (requests rejected, with reasons),
`reached_kick`, `events`.  DIR/strip.png: the frames side by side.
"""

from __future__ import annotations

import math
import pathlib

import numpy as np

from kinedyn import jsonout
from kinedyn.cli import CliError
from kinedyn.paths import DEFAULT_MODEL
from kinedyn.world_scene import run_world_scene

SEQUENCE = ("step_forward", "still", "kick")


def transition_figure(mode: str, impulse_ns: float, impulse_frame: int) -> dict:
    requests = [{"frame": 0, "action": a, "transition": mode, "timing": "after_current"} for a in SEQUENCE]
    impulses = []
    if impulse_ns > 0:
        impulses.append(
            {
                "frame": impulse_frame,
                "segment": "pelvis",
                "point": [0.0, 0.0, 0.12],
                "impulse": [0.0, 0.0, -impulse_ns],
            }
        )
    return {"first": "still", "requests": requests, "impulses": impulses}


def run_transition(mode="blend", impulse_ns=10.0, impulse_frame=80, frames=330):
    from kinedyn import core

    if mode not in ("blend", "connect"):
        raise CliError(f"--mode must be blend or connect (got {mode})")
    if not math.isfinite(impulse_ns) or impulse_ns < 0:
        raise CliError(f"--impulse must be a finite number >= 0 N·s (got {impulse_ns})")
    if frames < 1 or (impulse_ns > 0 and not 0 <= impulse_frame < frames):
        raise CliError(
            f"--frames must be >= 1 and --impulse-frame in [0, frames) (got {frames}, {impulse_frame})"
        )
    model = core.Model.load(str(DEFAULT_MODEL))
    run = run_world_scene([transition_figure(mode, impulse_ns, impulse_frame)], frames)
    return model, run


def _state(core, model, d):
    s = core.BodyState(model)
    s.root_position = d["root_position"]
    s.root_orientation = d["root_orientation"]
    s.q = d["q"]
    return s


def foot_slide_cm(model, run) -> float:
    """Largest distance a foot's segment origin moves from where its support began, while the
    support lasts (cm)."""
    from kinedyn import core

    feet = [model.find_segment("r_foot"), model.find_segment("l_foot")]
    start = [None, None]
    worst = 0.0
    for fr in run["frames"]:
        d = fr[0]
        kin = core.forward_kinematics(model, _state(core, model, d))
        for side in range(2):
            p = np.asarray(kin["origin"][feet[side]])
            if not d["foot_supporting"][side]:
                start[side] = None
                continue
            if start[side] is None:
                start[side] = p
            worst = max(worst, float(np.linalg.norm(p - start[side])))
    return 100.0 * worst


def transition_metrics(model, run, mode: str) -> dict:
    frames = [fr[0] for fr in run["frames"]]
    started = sorted({e["frame"] for e in run["events"] if e["kind"] == "action_started" and e["frame"] > 0})
    jump = 0.0
    for f in started:
        if 0 < f < len(frames):
            a, b = np.asarray(frames[f - 1]["desired"]["qd"]), np.asarray(frames[f]["desired"]["qd"])
            jump = max(jump, float(np.degrees(np.max(np.abs(b - a)))))
    rejected = [
        {"tick": e["frame"], "detail": e["detail"]}
        for e in run["events"]
        if e["kind"] in ("action_rejected", "reaction_rejected")
    ]
    events = [
        {"tick": e["frame"], "character": "0", "kind": e["kind"], "detail": e["detail"]}
        for e in run["events"]
        if e["kind"] not in ("collision",)
    ]
    return {
        "mode": mode,
        "frames": len(frames),
        "foot_slide_cm": foot_slide_cm(model, run),
        "max_joint_velocity_jump_deg_s": jump,
        "rejected": rejected,
        "reached_kick": any(
            e["kind"] == "action_started" and e["detail"].startswith("kick") for e in run["events"]
        ),
        "protective_step": any(
            e["kind"] == "reaction_started" and e["detail"].startswith("protective_step")
            for e in run["events"]
        ),
        "events": events,
    }


def transition_strip(model, run, path, every=10):
    from kinedyn import core, render

    frames = []
    for i in range(0, len(run["frames"]), every):
        d = run["frames"][i][0]
        want = core.forward_kinematics(model, _state(core, model, d["desired"]))
        ghost = render.figure_from_kinematics(model, want, color=render.ORANGE)
        ghost.radii = ghost.radii * 0.5
        fig = render.figure_from_kinematics(model, core.forward_kinematics(model, _state(core, model, d)))
        frames.append(render.Frame([ghost, fig], label=f"{i + 1:03d} {d['action'][:10]}"))
    render.render_strip(
        frames, path, camera=render.Camera(azimuth_deg=-75, elevation_deg=10), panel_size=(180, 280)
    )


def cmd_transition(args):
    out = pathlib.Path(args.out)
    model, run = run_transition(args.mode, args.impulse, args.impulse_frame, args.frames)
    metrics = transition_metrics(model, run, args.mode)
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(jsonout.dumps(metrics, indent=1) + "\n")
    transition_strip(model, run, out / "strip.png")
    print(
        f"transition ({args.mode}): foot slide {metrics['foot_slide_cm']:.2f} cm, joint velocity jump "
        f"{metrics['max_joint_velocity_jump_deg_s']:.0f} °/s, protective step {metrics['protective_step']}, "
        f"reached kick {metrics['reached_kick']}, rejected {len(metrics['rejected'])}"
    )
    print(f"wrote {out / 'metrics.json'} and {out / 'strip.png'}")
    return 0


def register(ssub):
    p = ssub.add_parser(
        "transition", help="still, step, still, kick with a step-back reaction (3.6, Figs. 3.8-3.9)"
    )
    p.add_argument(
        "--mode", choices=["blend", "connect"], required=True, help="transition type of the requests"
    )
    p.add_argument("--impulse", type=float, default=10.0, help="push on the pelvis from the front, N·s")
    p.add_argument(
        "--impulse-frame", type=int, default=80, help="frame of the push (the step's double support)"
    )
    p.add_argument("--frames", type=int, default=330, help="frames to run at 30 Hz (the kick ends by ~320)")
    p.add_argument("--out", required=True, help="output directory (metrics.json, strip.png)")
    p.set_defaults(func=cmd_transition)

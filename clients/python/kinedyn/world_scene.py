"""A scene of figures run through the in-process World (bindings/py_world.cpp), the server's own
world tick: per character the synthesizer (3.4), tracking and dynamic control (2.4, 2.5), the
simulator (2.3.3) and the reaction generator (3.5), then the collision stage.  The experiments
of dissertation 3.6 (`kinedyn scenario fight`, `kinedyn scenario transition`) run on it, so they
test what the server runs.

A figure is a dict: `position` (x, 0, z), `heading` (rad about +Y), `first` (an action requested
IMMEDIATE at frame 0 unless it is `still`, which every character starts in), `requests`
(frame, action, transition `blend`/`connect`, timing `after_current`/`immediate`) and `impulses`
(frame, segment, point in the segment's frame, impulse N·s world).  Frame f is the world's tick
f + 1 (the spawn is applied at tick 1); a request or impulse of frame f is applied before that
frame's step.

`run_world_scene` returns {"frames": [[figure dict per figure] per frame], "events": [...]}:
each figure dict has `root_position`, `root_orientation`, `q`, `qd` (world), `desired` (the target
motion now, same keys), `regime`, `fell`, `root_speed`, `root_acceleration` (the reaction
check's |ṗ|, |p̈|), `zmp_margin` (m, the output ZMP inside the support polygon, negative
outside, NaN unsupported), `figure_contact_impulse_ns` (Σ normal impulse from contacts with
other figures since the spawn, persisting contacts included), `foot_supporting` (right, left), `foot_anchor` (right, left: where the
supporting feet are held, world), `action`, `motion_time`; each event has `frame`, `figure`,
`kind`, `detail`, `value`.
"""

from __future__ import annotations

import numpy as np

# World event kinds as the scenarios name them (the world says action_ended).
_KIND = {"action_ended": "action_finished"}
_REACTION = {0: "right_foot", 1: "left_foot"}
_FALL = {0: "backward", 1: "forward"}


def _state(s) -> dict:
    return {
        "root_position": np.asarray(s.root_position),
        "root_orientation": np.asarray(s.root_orientation),
        "root_linear_velocity": np.asarray(s.root_linear_velocity),
        "q": np.asarray(s.q),
        "qd": np.asarray(s.qd),
    }


def _detail(e) -> str:
    kind = e["kind"]
    if kind in ("action_started", "action_ended"):
        return e["action"] or ""
    if kind == "action_rejected":
        return f"{e['action'] or ''}: {e['detail']}"
    if kind == "reaction_started":
        d = e["detail"]
        if d == "protective_step":
            return f"{d} {_REACTION.get(int(e['value']), '')}"
        if d == "fall":
            return f"{d} {_FALL.get(int(e['value']), '')}"
        return d
    if kind == "fell":
        return f"fall {_FALL.get(int(e['value']), '')}"
    if kind in ("impulse_received", "collision"):
        return e["segment"] or ""
    return e["detail"] or ""


def _value(e) -> float:
    if e["kind"] == "impulse_received":
        return float(np.linalg.norm(e["vector"]))
    if e["kind"] == "collision":
        return float(e["value"])
    return 0.0


def support_margin(point, polygon) -> float:
    """The signed ground-plane distance (m) of `point` (x, y, z) inside the convex `polygon`
    ((k, 3) vertices, y = 0): positive inside, negative outside (then minus the distance to the
    nearest edge line, a lower bound of the distance to the polygon), NaN with no polygon."""
    pts = np.asarray(polygon, dtype=float)[:, [0, 2]] if len(polygon) else np.zeros((0, 2))
    if len(pts) < 3:
        return float("nan")
    p = np.array([point[0], point[2]], dtype=float)
    centre = pts.mean(axis=0)
    margin = np.inf
    for a, b in zip(pts, np.roll(pts, -1, axis=0)):
        e = b - a
        length = np.linalg.norm(e)
        if length == 0.0:
            continue
        n = np.array([e[1], -e[0]]) / length
        if np.dot(centre - a, n) < 0.0:
            n = -n  # inward
        margin = min(margin, float(np.dot(p - a, n)))
    return margin


def run_world_scene(
    figures: list, frames: int, model: str = "humanoid", threads: int = 1, world_options: dict | None = None
) -> dict:
    """`world_options`: keyword arguments of core.World (e.g. strike_impedance, struck_impedance,
    reaction_forces: the collision stage's settings an experiment varies)."""
    from kinedyn import core

    w = core.World(threads=threads, **(world_options or {}))
    ids = []
    for f in figures:
        ids.append(
            w.spawn(model, position=tuple(f.get("position", (0.0, 0.0, 0.0))), heading=f.get("heading", 0.0))
        )
    figure_of = {cid: i for i, cid in enumerate(ids)}
    feet = None
    out_frames, events = [], []
    for frame in range(frames):
        for i, f in enumerate(figures):
            cid = ids[i]
            todo = []
            if frame == 0 and f.get("first", "still") != "still":
                todo.append({"action": f["first"], "transition": "blend", "timing": "immediate"})
            todo += [r for r in f.get("requests", []) if r["frame"] == frame]
            for r in todo:
                d = w.request_action(
                    cid, r["action"], r.get("transition", "blend"), r.get("timing", "after_current")
                )
                if not d["accepted"]:
                    events.append(
                        {
                            "frame": frame,
                            "figure": i,
                            "kind": "action_rejected",
                            "detail": f"{r['action']}: {d['reason']}",
                            "value": 0.0,
                        }
                    )
            for p in f.get("impulses", []):
                if p["frame"] == frame:
                    w.apply_impulse(
                        cid, p["segment"], tuple(p["impulse"]), point=tuple(p.get("point", (0, 0, 0)))
                    )
        w.tick()
        for e in w.events():
            if e["kind"] in ("spawned", "action_requested"):
                continue
            events.append(
                {
                    "frame": e["tick"] - 1,
                    "figure": figure_of.get(e["character_id"], -1),
                    "kind": _KIND.get(e["kind"], e["kind"]),
                    "detail": _detail(e),
                    "value": _value(e),
                }
            )
        figs = []
        for cid in ids:
            m = w.motion(cid)
            if feet is None:
                names = list(m["limb_names"])
                feet = [names.index("r_foot"), names.index("l_foot")]
            d = _state(w.body_state(cid))
            diag = w.diagnostics(cid)
            d.update(
                desired=_state(m["desired"]),
                regime=diag["regime"],
                fell=diag["fell"],
                zmp_margin=support_margin(diag["zmp"], diag["support_polygon"])
                if diag["supported"]
                else float("nan"),
                figure_contact_impulse_ns=diag["figure_contact_impulse_ns"],
                root_speed=m["root_speed"],
                root_acceleration=m["root_acceleration"],
                foot_supporting=(m["limb_supporting"][feet[0]], m["limb_supporting"][feet[1]]),
                foot_anchor=(np.asarray(m["limb_anchor"][feet[0]]), np.asarray(m["limb_anchor"][feet[1]])),
                action=m["action"],
                motion_time=m["motion_time"],
            )
            figs.append(d)
        out_frames.append(figs)
    return {"frames": out_frames, "events": events}

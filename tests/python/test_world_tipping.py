"""The Tipping regime in the real World (core/sim/character_simulation.hpp; dissertation 2.3.3,
Figure 2.3): a standing figure pushed on the chest rocks back about the edge of its heels as a
rigid body, its muscles holding its pose relative to its feet; with its centre of mass back over
its soles gravity turns them back down, they land flat where they were, and it stands.  A hard
push still fells it.

Until session 7 the tracking pulled the pelvis back upright in the world while the tipping kept
tilting the feet's anchors: a 20 N·s push at the chest left the soles on their edge, the figure
in the Tipping regime for 3 s (tip angle growing, pelvis upright), then "falling"."""

import numpy as np

from kinedyn import core
from kinedyn.paths import DEFAULT_MODEL

MODEL = core.Model.load(str(DEFAULT_MODEL))
FEET = [MODEL.find_segment("r_foot"), MODEL.find_segment("l_foot")]
FLAT_FOOT_HEIGHT = 0.08  # m, the ankle above a flat sole (data/models/humanoid.json)


def push_chest(ns, ticks):
    """A standing figure (no other input) pushed from the front at the chest's origin."""
    w = core.World()
    cid = w.spawn("humanoid")
    w.tick()
    w.events()
    before = w.segment_positions(cid).copy()
    w.apply_impulse(cid, "chest", (0.0, 0.0, -ns))
    frames = []
    for _ in range(ticks):
        w.tick()
        frames.append((w.diagnostics(cid), w.segment_positions(cid).copy()))
    return before, frames, w.events()


def test_a_20_ns_chest_push_rocks_the_figure_on_its_heels_and_its_soles_come_back_down_flat():
    before, frames, events = push_chest(20.0, 200)
    regimes = [d["regime"] for d, _ in frames]
    angles = [d["tip_angle"] for d, _ in frames]
    # It rocks back about its heels: a real rotation of the whole figure (0.24 rad measured) ...
    assert 0.1 < max(angles) < 0.4
    # ... comes back down and stays balanced (back on its soles at tick ~75 measured).
    last_tipping = max(i for i, r in enumerate(regimes) if r == "tipping")
    assert last_tipping < 150
    assert all(r == "balanced" for r in regimes[last_tipping + 1 :])
    # No fall (the outcome is dynamic control, or a protective step).
    assert not any(e["kind"] in ("fall", "fell") for e in events)
    assert not any(e["kind"] == "reaction_started" and e["detail"].startswith("fall") for e in events)
    assert not any(d["fell"] for d, _ in frames)
    # The soles are flat on the ground where they were, the pelvis at standing height.
    end = frames[-1][1]
    for seg in FEET:
        assert abs(end[seg][1] - FLAT_FOOT_HEIGHT) < 1e-3
        assert np.linalg.norm(end[seg] - before[seg]) < 0.01
    assert end[0][1] > 0.9


def test_a_hard_chest_push_still_fells_the_figure():
    _, frames, events = push_chest(100.0, 120)
    kinds = [e["kind"] for e in events]
    assert "fall" in kinds and "fell" in kinds
    assert any(e["kind"] == "reaction_started" and e["detail"].startswith("fall") for e in events)
    assert min(p[0][1] for _, p in frames) < 0.4  # the pelvis near the floor


def test_the_tipping_rate_follows_gravity_not_the_whipping_joints():
    """The 0.66 m fight's striker alone (docs/reactions.md, session 9): `lunge_punch` at the same
    spawns, the struck figure despawned before the tangle.  Tipping on the edge of its soles with
    its arm whipping, the ZMP's moment (the joints' own reaction included) asked for ~600 rad/s²
    about the edge: its tip angle went from 0.36 to 1.14 rad in one step and it left the ground
    at 15 m/s, its pelvis turning at the free-flight bound (25 rad/s).  A rigid figure tipping
    about an edge under gravity gets at most m g r / I ≈ 10 rad/s² (an inverted pendulum): one
    step turns it by a tenth of a radian at most, and it leaves the ground at a falling body's
    speed (3.5 m/s and 9.5 rad/s measured)."""
    w = core.World()
    left = w.spawn("humanoid")
    right = w.spawn("humanoid", position=(0.0, 0.0, 0.66), heading=np.pi)
    w.request_action(right, "lunge_punch", "blend", "immediate")
    regime, angle = "balanced", 0.0
    steps, speeds, rates, regimes = [], [], [], set()
    for tick in range(90):
        if tick == 46:
            w.despawn(left)
        w.tick()
        d = w.diagnostics(right)
        if regime == "tipping":
            steps.append(abs(d["tip_angle"] - angle))
        regime, angle = d["regime"], d["tip_angle"]
        regimes.add(regime)
        b = w.body_state(right)
        speeds.append(np.linalg.norm(b.root_linear_velocity))
        rates.append(np.linalg.norm(b.root_angular_velocity))
    assert {"tipping", "unsupported"} <= regimes  # it still tips and leaves the ground
    assert 0.0 < max(steps) < 0.2  # rad in one step (0.78 before)
    assert max(speeds) < 6.0  # m/s (14.9 before)
    assert max(rates) < 15.0  # rad/s (25, the free-flight bound, before)

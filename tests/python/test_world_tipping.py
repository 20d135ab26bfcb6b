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

"""Requested actions performed by the real World (bindings/py_world.cpp): the simulator tracks the
synthesizer's target motion (dissertation 3.4, Figure 3.1), so a punch moves the wrist forward
with the figure on its feet, and a step forward moves the pelvis forward while the supporting
feet stay where they are."""

import numpy as np

from kinedyn import core
from kinedyn.paths import DEFAULT_MODEL

MODEL = core.Model.load(str(DEFAULT_MODEL))
HEADING = 0.6
FORWARD = np.array([np.sin(HEADING), 0.0, np.cos(HEADING)])


def perform(action, ticks):
    w = core.World()
    cid = w.spawn("humanoid", position=(1.0, 0.0, 2.0), heading=HEADING)
    w.tick()
    w.events()
    decision = w.request_action(cid, action)
    assert decision["accepted"], decision
    frames = []
    for _ in range(ticks):
        w.tick()
        frames.append((w.segment_positions(cid).copy(), w.motion(cid), w.diagnostics(cid)))
    return frames, w.events()


def test_a_requested_punch_moves_the_wrist_forward_and_the_figure_stays_up():
    frames, events = perform("punch", 75)
    hand, foot = MODEL.find_segment("r_hand"), MODEL.find_segment("r_foot")
    start = frames[0][0]
    reach = max(float((s[hand] - start[hand]) @ FORWARD) for s, _, _ in frames)
    assert reach > 0.5  # the fist goes 0.6 m ahead (data/actions/punch.json), from hanging
    assert [e["action"] for e in events if e["kind"] == "action_started"] == ["punch"]
    assert any(e["kind"] == "action_ended" and e["action"] == "punch" for e in events)
    assert not any(e["kind"] in ("fall", "reaction_started") for e in events)
    assert min(s[0][1] for s, _, _ in frames) > 0.85  # the pelvis stays at standing height
    assert all(not d["fell"] for _, _, d in frames)
    last, motion, diag = frames[-1]
    assert motion["action"] == "punch" and motion["action_finished"] and diag["regime"] == "balanced"
    assert np.linalg.norm(last[foot] - start[foot]) < 0.005  # planted throughout
    assert float((last[hand] - start[hand]) @ FORWARD) < 0.06  # the arm came back


def test_a_requested_step_forward_moves_the_root_and_supporting_feet_do_not_slide():
    frames, events = perform("step_forward", 150)  # the step takes 4.4 s
    feet = [MODEL.find_segment("r_foot"), MODEL.find_segment("l_foot")]
    start = frames[0][0]
    advance = float((frames[-1][0][0] - start[0]) @ FORWARD)
    assert 0.25 < advance < 0.35  # the action moves the pelvis 0.30 m
    for seg in feet:  # both feet end 0.30 m ahead
        assert 0.25 < float((frames[-1][0][seg] - start[seg]) @ FORWARD) < 0.35
    slide, held = 0.0, [None, None]
    for s, motion, _ in frames:
        for side, seg in enumerate(feet):
            if not motion["limb_supporting"][side]:
                held[side] = None
                continue
            if held[side] is None:
                held[side] = s[seg].copy()
            slide = max(slide, float(np.linalg.norm(s[seg] - held[side])))
    assert slide < 0.01  # m, while supporting
    assert not any(e["kind"] in ("fall", "fell") for e in events)
    assert all(not d["fell"] for _, _, d in frames)
    assert frames[-1][2]["regime"] == "balanced" and frames[-1][0][0][1] > 0.85


def test_a_fallen_figure_comes_to_rest_then_stands_up_and_stays_up():
    w = core.World()
    cid = w.spawn("humanoid", position=(0.0, 0.0, 0.0))
    w.tick()
    w.events()
    w.apply_impulse(cid, "chest", (0.0, 0.0, -300.0), point=(0.0, 0.1, 0.1))
    heights, regimes, actions = [], [], []
    for _ in range(200):
        w.tick()
        heights.append(w.root_transform(cid)[0][1])
        regimes.append(w.diagnostics(cid)["regime"])
        actions.append(w.motion(cid)["action"])
    events = w.events()
    kinds = [e["kind"] for e in events]
    # Thrown down: the prepared fall (3.5.2), the figure on the floor when it has ended ...
    assert "fall" in kinds and "reaction_started" in kinds and "fell" in kinds
    # ... each reactive action (the fall, then the stand-up) reported as it starts, at the tick of
    # its reaction, like a requested action.
    started = [(e["tick"], e["action"]) for e in events if e["kind"] == "action_started"]
    reaction_ticks = [e["tick"] for e in events if e["kind"] == "reaction_started"]
    assert started[0] == (reaction_ticks[0], "fall_backward")
    # The stand-up of the side it lies on: thrown this hard it tumbles and lands face down
    # (since session 8: stand_up_from_front; it landed on its back before).
    assert [a for _, a in started][:2] == ["fall_backward", "stand_up_from_front"]
    assert min(heights) < 0.3
    # ... then, at rest, its stand-up with the ground holding it (the lying regime) ...
    first_lying = regimes.index("lying")
    assert actions[first_lying].startswith("stand_up_from_")
    assert max(np.abs(np.diff(heights[first_lying - 5 : first_lying]))) < 0.02  # at rest before
    # ... which ends on its feet: recovered, standing, balanced, for the rest of the run.
    assert "recovered" in kinds and kinds.count("fell") == 1
    up = len(regimes) - regimes[::-1].index("lying")
    assert up < 160
    assert all(r == "balanced" for r in regimes[up:])
    assert min(heights[up:]) > 0.85
    assert not w.diagnostics(cid)["fell"]


def test_the_kick_and_the_step_back_play_to_their_end_on_their_feet():
    # Until session 7 both tipped their figure over: the kick's ZMP left the stance sole by 80 cm
    # when its foot lifted, the step back's by 23 cm (tools/check_action_balance.py).
    for action, ticks in (("kick", 115), ("step_back", 140)):
        frames, events = perform(action, ticks)
        assert not any(e["kind"] in ("fall", "fell", "reaction_started") for e in events), action
        assert any(e["kind"] == "action_ended" and e["action"] == action for e in events), action
        assert all(not d["fell"] and d["regime"] != "unsupported" for _, _, d in frames), action
        assert frames[-1][2]["regime"] == "balanced" and frames[-1][0][0][1] > 0.9, action

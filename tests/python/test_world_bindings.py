"""The in-process World (bindings/py_world.cpp): the server's world tick, driven from Python.

A standing character under dynamic control, a push it absorbs and one it falls from, two
characters pushed apart, a skirt, diagnostics, determinism across thread counts, and errors.
"""

import numpy as np
import pytest

from kinedyn import core


def world(**kw):
    return core.World(**kw)


def test_a_character_stands_and_reports_its_pose():
    w = world()
    cid = w.spawn("humanoid", position=(1.0, 0.0, -2.0), heading=0.5)
    assert w.character_ids == []  # applied at the next tick
    w.tick()
    assert w.character_ids == [cid] and w.tick_count == 1
    pos, rot = w.root_transform(cid)
    assert np.allclose(pos[[0, 2]], [1.0, -2.0]) and 0.8 < pos[1] < 1.1
    assert np.allclose(rot, [np.cos(0.25), 0.0, np.sin(0.25), 0.0])
    joints = w.joint_rotations(cid)
    segs = w.segment_positions(cid)
    assert joints.shape == (18, 4) and segs.shape == (18, 3)
    assert np.allclose(joints[1:], [1.0, 0.0, 0.0, 0.0], atol=1e-6)  # the still posture: at rest
    events = w.events()
    assert [e["kind"] for e in events] == ["spawned"] and events[0]["character_id"] == cid
    assert w.events() == []  # since the last call
    w.tick(60)
    pos2, _ = w.root_transform(cid)
    assert np.abs(pos2 - pos).max() < 0.01
    d = w.diagnostics(cid)
    assert d["regime"] == "balanced" and not d["fell"] and d["supported"] and d["balanced"]
    assert len(d["support_polygon"]) >= 4  # both soles
    assert abs(d["zmp"][1]) < 1e-12 and d["clip"] == "still"
    state = w.body_state(cid)
    assert np.allclose(state.root_position, pos2)


def test_a_small_push_is_absorbed_and_a_huge_one_makes_it_fall():
    w = world()
    small, huge = w.spawn(position=(0.0, 0.0, 0.0)), w.spawn(position=(5.0, 0.0, 0.0))
    w.tick()
    w.events()
    w.apply_impulse(small, "chest", (0.0, 0.0, -15.0), point=(0.0, 0.1, 0.1))
    w.apply_impulse(huge, "chest", (0.0, 0.0, -300.0), point=(0.0, 0.1, 0.1))
    peak, lowest, regimes = 0.0, np.inf, set()
    for _ in range(150):
        w.tick()
        peak = max(peak, np.abs(w.body_state(small).q).max())
        lowest = min(lowest, w.root_transform(huge)[0][1])
        regimes.add(w.diagnostics(huge)["regime"])
    kinds = [(e["kind"], e["character_id"]) for e in w.events()]
    assert ("impulse_received", small) in kinds and ("fall", huge) in kinds
    assert ("fall", small) not in kinds
    assert peak > 0.3  # the push shows (rad) ...
    assert np.abs(w.body_state(small).q).max() < 0.15  # ... and the still posture is regained
    assert w.diagnostics(small)["regime"] == "balanced"
    # The huge push throws the other one down (its prepared fall, 3.5.2): on the floor, then,
    # once at rest, its stand-up with the ground holding it (the lying regime).
    assert ("reaction_started", huge) in kinds and ("fell", huge) in kinds
    assert lowest < 0.3
    assert "lying" in regimes


def test_overlapping_characters_are_pushed_apart():
    w = world()
    a, b = w.spawn(position=(0.0, 0.0, 0.0)), w.spawn(position=(0.25, 0.0, 0.0))
    w.tick(30)
    gap = w.root_transform(b)[0][0] - w.root_transform(a)[0][0]
    assert gap > 0.4
    assert any(e["kind"] == "collision" for e in w.events())


def test_skirt_mesh_is_finite_and_moves_with_the_character():
    w = world()
    cid = w.spawn(position=(2.0, 0.0, 1.0), garment="skirt")
    plain = w.spawn(position=(-2.0, 0.0, 1.0))
    w.tick(20)
    assert w.garment_count == 1 and w.cloth(plain) is None
    coarse = w.cloth(cid, "coarse")
    assert coarse["garment"] == "skirt" and coarse["positions"].shape == (66, 3)
    assert len(coarse["triangles"]) == 108
    tess = w.cloth(cid)
    assert tess["positions"].shape[0] > 66 and len(tess["triangles"]) == 1944
    assert np.isfinite(tess["positions"]).all() and np.isfinite(tess["normals"]).all()
    assert np.allclose(np.linalg.norm(tess["normals"], axis=1), 1.0, atol=1e-6)
    pelvis = w.segment_positions(cid)[0]
    c0 = coarse["positions"].mean(axis=0)
    assert np.linalg.norm((c0 - pelvis)[[0, 2]]) < 0.1
    w.apply_impulse(cid, "chest", (0.0, 0.0, -200.0), point=(0.0, 0.1, 0.1))
    w.tick(30)
    c1 = w.cloth(cid, "coarse")["positions"]
    assert np.isfinite(c1).all()
    assert np.linalg.norm(c1.mean(axis=0) - c0) > 0.2  # it went down with the character
    pelvis = w.segment_positions(cid)[0]
    assert np.linalg.norm((c1.mean(axis=0) - pelvis)[[0, 2]]) < 0.5


def run_log(threads):
    w = world(threads=threads)
    ids = [
        w.spawn(
            position=(1.2 * i - 3.0, 0.0, 0.4 * (i % 2)), heading=0.3 * i, garment="skirt" if i == 2 else ""
        )
        for i in range(6)
    ]
    out = []
    for t in range(40):
        if t == 5:
            w.apply_impulse(ids[1], "head", (30.0, 0.0, 5.0))
            w.apply_force(ids[3], "chest", (0.0, 0.0, 400.0), 0.2)
            w.attach_load(ids[4], "right", 4.0)
        if t == 12:
            w.apply_impulse(ids[2], "chest", (-150.0, 0.0, 0.0))
        w.tick()
        out.append(
            np.concatenate(
                [np.concatenate([*w.root_transform(i), w.joint_rotations(i).ravel()]) for i in ids]
            )
        )
        out.append(w.cloth(ids[2])["positions"].ravel())
    return out, w.events()


def test_same_commands_give_identical_frames_with_one_and_two_threads():
    one, ev1 = run_log(1)
    two, ev2 = run_log(2)
    assert len(one) == len(two)
    for a, b in zip(one, two):
        assert np.array_equal(a, b)
    assert [(e["kind"], e["tick"], e["character_id"]) for e in ev1] == [
        (e["kind"], e["tick"], e["character_id"]) for e in ev2
    ]


def test_loads_forces_and_action_requests():
    w = world()
    cid = w.spawn()
    w.tick()
    w.events()
    w.attach_load(cid, "left", 5.0)
    with pytest.raises(core.KinedynError, match="already holds"):
        w.attach_load(cid, "left", 1.0)
    w.apply_force(cid, "chest", (30.0, 0.0, 0.0), 0.1)
    w.tick(4)
    kinds = [e["kind"] for e in w.events()]
    assert kinds == ["load_attached", "force_started", "force_ended"]
    assert w.release_load(cid, "left") == 5.0
    decision = w.request_action(cid, "squat", "blend", "immediate")
    assert set(decision) == {"accepted", "reason", "start_tick"}
    if not decision["accepted"]:
        assert decision["reason"] and decision["start_tick"] is None


def test_bad_requests_are_clear_errors():
    w = world()
    cid = w.spawn()
    with pytest.raises(core.KinedynError, match="has not appeared yet"):
        w.root_transform(cid)
    w.tick()
    with pytest.raises(core.KinedynError, match="segment: 'tail' is not a segment"):
        w.apply_impulse(cid, "tail", (1.0, 0.0, 0.0))
    with pytest.raises(core.KinedynError, match="impulse: must be finite"):
        w.apply_impulse(cid, "head", (float("nan"), 0.0, 0.0))
    with pytest.raises(core.KinedynError, match="garment: no garment 'tutu'"):
        w.spawn(garment="tutu")
    with pytest.raises(core.KinedynError, match="model: no model 'robot'"):
        w.spawn("robot")
    with pytest.raises(core.KinedynError, match="position.y: must be 0"):
        w.spawn(position=(0.0, 1.0, 0.0))
    with pytest.raises(core.KinedynError, match="character_id: no character 99"):
        w.apply_force(99, "head", (1.0, 0.0, 0.0), 0.1)
    with pytest.raises(core.KinedynError, match="transition: 'fade'"):
        w.request_action(cid, "squat", "fade")
    with pytest.raises(core.KinedynError, match="threads: must be >= 1"):
        core.World(threads=0)

"""What the viewer's stream carries beyond poses (issue 9), on the real server: the target
(input) motion of each character (Subscription.target, Frame.targets) and compact garment
vertices (Subscription.cloth_encoding = CLOTH_ENCODING_QUANTIZED, frames.proto GarmentFrame)."""

import time

import numpy as np
import pytest

from kinedyn import _core
from kinedyn.client import connect
from kinedyn.client.frames import oct_decode
from kinedyn.paths import DATA_DIR
from kinedyn.viewer.wire import ModelInfo, quat_mul

MODEL = DATA_DIR / "models" / "humanoid.json"
DT = 1.0 / 30.0


@pytest.fixture(scope="module")
def actions():
    return _core.ActionLibrary.load(str(DATA_DIR), _core.Model.load(str(MODEL)))


def axis_quat(axis, angle):
    """(N,) angles about a unit axis → (N, 4) quaternions (w, x, y, z)."""
    h = 0.5 * np.asarray(angle, dtype=np.float64)
    return np.concatenate([np.cos(h)[:, None], np.sin(h)[:, None] * np.asarray(axis)[None, :]], axis=1)


def joint_rotations(info: ModelInfo, q: np.ndarray) -> np.ndarray:
    """A clip sample's joint angles → (S, 4) joint rotations: each segment's DOFs in model order,
    R = R_a0(θ0) R_a1(θ1) R_a2(θ2) (forward_kinematics.hpp, joint_rotation)."""
    s = info.skeleton.segment_count
    out = np.tile([1.0, 0.0, 0.0, 0.0], (s, 1))
    for k, (seg, axis) in enumerate(zip(info.dof_segment, info.dof_axis)):
        out[seg] = quat_mul(out[seg][None], axis_quat(axis, [q[k]]))[0]
    return out


def same_rotations(a: np.ndarray, b: np.ndarray) -> float:
    """The largest component difference of two (S, 4) quaternion sets, q and −q alike."""
    sign = np.where(np.sum(a * b, axis=1) < 0, -1.0, 1.0)[:, None]
    return float(np.max(np.abs(a - sign * b)))


def frames_until(stream, pred, seconds=20.0):
    end = time.monotonic() + seconds
    for f in stream:
        if pred(f):
            return f
        assert time.monotonic() < end, "timed out reading frames"
    raise AssertionError("the stream ended")


def test_the_target_of_a_standing_character_is_the_still_posture(server, actions):
    """A character spawned at (1, 0, 2) facing 0.5 rad tracks the still action (3.6: every joint
    angle zero, the pelvis at standing height): its target in the stream is that posture, placed
    where it was spawned."""
    info = ModelInfo(MODEL)
    still = actions.clip("still").sample(0.5)
    heading = 0.5
    h = np.array([np.cos(heading / 2), 0.0, np.sin(heading / 2), 0.0])
    with connect(server.address, name="targets") as c:
        world = c.create_world("targets-still").world_id
        cid = c.spawn(world, (1.0, 0.0, 2.0), heading).character_id
        for encoding, tol_q, tol_p in (("FULL", 1e-6, 1e-5), ("QUANTIZED", 1.5e-3, 2e-3)):
            with c.frames(world, [cid], encoding=encoding, target=True) as stream:
                f = frames_until(stream, lambda f: f.targets and f.tick > 3)
            pos, rot = f.target_of(cid)
            assert rot.shape == (18, 4)
            expected = joint_rotations(info, still["q"])
            expected[0] = quat_mul(h[None], np.asarray(still["root_orientation"])[None])[0]
            assert same_rotations(rot, expected) < tol_q, (encoding, rot, expected)
            c_, s_ = np.cos(heading), np.sin(heading)
            r = np.asarray(still["root_position"])
            placed = np.array([c_ * r[0] + s_ * r[2] + 1.0, r[1], -s_ * r[0] + c_ * r[2] + 2.0])
            np.testing.assert_allclose(pos, placed, atol=tol_p)
        # Without the flag, no targets (and the pose stream is as before).
        with c.frames(world, [cid], encoding="FULL") as stream:
            f = next(stream)
            assert not f.targets and f.poses


def test_the_target_of_a_punch_is_the_punch_clip(server, actions):
    """After the blend into an immediately requested punch (3.4, its t_init), the target's joint
    rotations are the punch clip's at the action's own time, tick by tick."""
    info = ModelInfo(MODEL)
    punch = actions.clip("punch")
    with connect(server.address, name="targets") as c:
        world = c.create_world("targets-punch").world_id
        cid = c.spawn(world, (0.0, 0.0, 0.0)).character_id
        targets = {}
        started = None
        with c.frames(world, [cid], encoding="FULL", target=True) as stream:
            frames_until(stream, lambda f: f.tick > 5)
            assert c.request_action(cid, "punch", "BLEND", "IMMEDIATE").accepted
            for f in stream:
                for e in f.events:
                    if e.kind == "ACTION_STARTED" and e.action == "punch":
                        started = f.tick
                if started is not None:
                    targets[f.tick] = f.target_of(cid)
                    if f.tick > started + round(punch.t_total / DT):
                        break
    assert started is not None
    # The action's clock starts with the ACTION_STARTED tick; which tick is its t = 0 is the
    # synthesizer's bookkeeping, so the best of a few offsets is taken — once, for every frame.
    window = [t for t in targets if punch.t_init + 0.1 <= (t - started) * DT <= punch.t_total - 0.1]
    assert len(window) > 20
    best = None
    for offset in range(-2, 3):
        err = 0.0
        for t in window:
            s = punch.sample((t - started + offset) * DT)
            err = max(err, same_rotations(targets[t][1][1:], joint_rotations(info, s["q"])[1:]))
            # The synthesizer places the action on the ground plane (x, z, heading): height is
            # the clip's.
            err = max(err, abs(targets[t][0][1] - s["root_position"][1]))
        best = err if best is None else min(best, err)
    assert best < 1e-3, best
    # And it is the punch, not the still posture: the right arm's target moves.
    arm = info.skeleton.segment_names.index("r_upper_arm")
    still = np.array([1.0, 0.0, 0.0, 0.0])
    assert max(same_rotations(targets[t][1][arm : arm + 1], still[None]) for t in window) > 0.1


def test_quantized_cloth_is_within_its_bound_of_the_full_floats(server):
    """The same tick of a skirt from a FULL and a QUANTIZED subscription: positions within
    (box_max − box_min) / 131070 per axis (plus float32's own rounding), normals within 1°; 8
    bytes a vertex instead of 24; triangles only when they change (and once a second)."""
    with connect(server.address, name="cloth") as c:
        world = c.create_world("cloth-compact").world_id
        cid = c.spawn(world, (0.0, 0.0, 0.0), garment="skirt").character_id
        full = c.frames(world, [cid], cloth="TESSELLATED", decode_poses=False)
        quant = c.frames(world, [cid], cloth="TESSELLATED", cloth_encoding="QUANTIZED", decode_poses=False)
        try:
            got_full, got_quant = {}, {}
            end = time.monotonic() + 30
            while len(set(got_full) & set(got_quant)) < 40:
                assert time.monotonic() < end, "no common ticks"
                f = next(full)
                got_full[f.tick] = f
                q = next(quant)
                got_quant[q.tick] = q
        finally:
            full.cancel()
            quant.cancel()
    common = sorted(set(got_full) & set(got_quant))
    worst_p, worst_n = 0.0, 0.0
    from kinedyn._proto.v1 import frames_pb2

    for tick in common:
        gf = got_full[tick].garments[0]
        gq = got_quant[tick].garments[0]
        raw = frames_pb2.Frame.FromString(got_quant[tick].raw).garments[0]
        assert raw.encoding == 1 and not raw.positions and not raw.normals
        n = gf.positions.shape[0]
        assert n > 100 and gq.positions.shape == (n, 3)
        assert len(raw.quantized_positions) == 6 * n and len(raw.quantized_normals) == 2 * n
        lo = np.array([raw.box_min.x, raw.box_min.y, raw.box_min.z])
        hi = np.array([raw.box_max.x, raw.box_max.y, raw.box_max.z])
        # The box is the vertices' own bounding box (of the exact positions).
        np.testing.assert_allclose(gf.positions.min(axis=0), lo, atol=1e-6)
        np.testing.assert_allclose(gf.positions.max(axis=0), hi, atol=1e-6)
        bound = (hi - lo) / 131070.0 + np.abs(gf.positions) * 2.0**-24  # + float32 rounding
        err = np.abs(gq.positions - gf.positions)
        assert np.all(err <= bound + 1e-12), (tick, float(np.max(err - bound)))
        worst_p = max(worst_p, float(err.max()))
        cos = np.clip(np.sum(gq.normals * gf.normals, axis=1), -1.0, 1.0)
        angle = np.degrees(np.arccos(cos))
        assert angle.max() < 1.0, (tick, angle.max())
        worst_n = max(worst_n, float(angle.max()))
        # Both streams send the triangles on the same ticks: the first and once a second.
        assert bool(gf.triangles is not None) and bool(gq.triangles is not None)
    sizes_f = [got_full[t].nbytes for t in common]
    sizes_q = [got_quant[t].nbytes for t in common]
    assert np.median(sizes_q) < 0.4 * np.median(sizes_f), (np.median(sizes_q), np.median(sizes_f))
    with_indices = [t for t in common if frames_pb2.Frame.FromString(got_quant[t].raw).garments[0].indices]
    assert len(with_indices) <= 1 + len(common) // 30, with_indices
    print(f"cloth: worst position error {worst_p * 1e6:.1f} µm, normal {worst_n:.2f}°, "
          f"frame {np.median(sizes_q):.0f} B quantized vs {np.median(sizes_f):.0f} B full")  # fmt: skip


def test_oct_decode_of_the_axes_and_an_unknown_cloth_encoding_is_refused(server):
    np.testing.assert_allclose(oct_decode(np.array([[0, 0], [127, 0], [0, -127]])),
                               [[0, 0, 1], [1, 0, 0], [0, -1, 0]], atol=1e-12)  # fmt: skip
    np.testing.assert_allclose(oct_decode(np.array([[127, 127], [-127, -127]])), [[0, 0, -1]] * 2, atol=1e-12)
    from kinedyn.client import KinedynError

    with connect(server.address, name="cloth") as c:
        world = c.create_world("cloth-bad").world_id
        with pytest.raises(KinedynError) as err:
            next(iter(c.frames(world, cloth="TESSELLATED", cloth_encoding=7)))
        assert (
            err.value.code.name == "INVALID_ARGUMENT"
            and "cloth_encoding: unknown value 7" in err.value.message
        )

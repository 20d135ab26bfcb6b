#!/usr/bin/env python3
"""Writes the built-in keyframed actions data/actions/{step_forward,step_back,punch,lunge_punch,kick}.json.

The dissertation's experiments (3.6) use still, step forward, punch and kick actions "created
so that all the initial and terminal postures are same in order to perform smooth transition
between each other" (Figure 3.8 (a)).  Here every action starts and ends in the still posture
(data/actions/still.json: all angles zero, the pelvis at its standing height, both feet on
the ground) and is written as kinedyn-keyframes/1 (data/actions/README.md).

Keys give the pelvis offset and, per foot, where its ankle is (and the foot's pitch); the leg
angles of every key are solved here by planar analytic IK for the humanoid's leg lengths, so
that a key where a foot is supporting has exactly the pose the baker's IK holds it in (the
legs leave and reach their supports without a jump).  Run from the repo root:
    python3 tools/make_actions.py
"""

import json
import math
import pathlib

MODEL = json.loads(pathlib.Path("data/models/humanoid.json").read_text())
SEG = {s["name"]: s for s in MODEL["segments"]}
HIP_X = abs(SEG["l_thigh"]["offset"][0])
THIGH = abs(SEG["l_shank"]["offset"][1])
SHANK = abs(SEG["l_foot"]["offset"][1])
ANKLE_H = 0.08  # standing ankle height above the sole plane (the model's rest pose)
ROOT_H = THIGH + SHANK + ANKLE_H
R_SIDE = -1.0  # the right side has x < 0 (+X is the character's left)


def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return [[1, 0, 0], [0, c, -s], [0, s, c]]


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, 0, s], [0, 1, 0], [-s, 0, c]]


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, -s, 0], [s, c, 0], [0, 0, 1]]


def mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def tr(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def apply(m, v):
    return [sum(m[i][k] * v[k] for k in range(3)) for i in range(3)]


def root_rotation(pitch, yaw, roll):
    """R = Ry(yaw) Rx(pitch) Rz(roll), as the keyframe format defines it."""
    return mul(rot_y(yaw), mul(rot_x(pitch), rot_z(roll)))


def leg_ik(side, root, root_rot, ankle, foot_pitch):
    """Hip (z, y, x), knee (x), ankle (y, z, x) angles in degrees putting the ankle at `ankle`
    (world) with the foot at heading 0 and pitch `foot_pitch` (rad, toes down > 0)."""
    hip = [side * HIP_X, 0.0, 0.0]
    rel = [ankle[i] - root[i] for i in range(3)]
    v = apply(tr(root_rot), rel)
    v = [v[i] - hip[i] for i in range(3)]
    a = math.atan2(v[0], -v[1])  # hip abduction about Z
    r = math.hypot(v[0], v[1])
    d = math.hypot(r, v[2])
    d = min(d, THIGH + SHANK)
    ck = (d * d - THIGH * THIGH - SHANK * SHANK) / (2 * THIGH * SHANK)
    knee = math.acos(max(-1.0, min(1.0, ck)))
    beta = math.atan2(-v[2], r)
    ca = (THIGH * THIGH + d * d - SHANK * SHANK) / (2 * THIGH * d)
    hip_x = beta - math.acos(max(-1.0, min(1.0, ca)))
    # Ankle: R_root Rz(a) Rx(hip_x + knee) R_ankle = Rx(foot_pitch), R_ankle = Ry Rz Rx.
    shank = mul(root_rot, mul(rot_z(a), rot_x(hip_x + knee)))
    m = mul(tr(shank), rot_x(foot_pitch))
    az = math.asin(max(-1.0, min(1.0, m[1][0])))
    ax = math.atan2(-m[1][2], m[1][1])
    ay = math.atan2(-m[2][0], m[0][0])
    p = "r_" if side < 0 else "l_"
    deg = math.degrees
    return {
        p + "hip_z": deg(a),
        p + "hip_x": deg(hip_x),
        p + "knee_x": deg(knee),
        p + "ankle_y": deg(ay),
        p + "ankle_z": deg(az),
        p + "ankle_x": deg(ax),
    }


REST_R = (R_SIDE * HIP_X, ANKLE_H, 0.0)
REST_L = (HIP_X, ANKLE_H, 0.0)


def F(frames):
    """A time on the 30 Hz frame grid (supports begin on frames: the baker anchors a foot at the
    first frame of its support)."""
    return frames / 30.0


def key(t, root=(0, 0, 0), rot=(0, 0, 0), right=None, left=None, joints=None):
    """A key: pelvis offset, root rotation (deg), ankles (x, y, z[, pitch deg]) per foot."""
    return {"t": t, "root": root, "rot": rot, "right": right, "left": left, "joints": joints or {}}


def write(name, description, keys, constraints, t_init=0.3, t_term=0.3):
    out_keys = []
    for k in keys:
        root = [k["root"][0], ROOT_H + k["root"][1], k["root"][2]]
        rot = [math.radians(x) for x in k["rot"]]
        rr = root_rotation(*rot)
        joints = dict(k["joints"])
        for side, foot in ((R_SIDE, k["right"]), (1.0, k["left"])):
            if foot is None:
                foot = REST_R if side < 0 else REST_L
            pitch = math.radians(foot[3]) if len(foot) > 3 else 0.0
            joints.update(leg_ik(side, root, rr, foot[:3], pitch))
        entry = {"t": k["t"]}
        if any(k["root"]):
            entry["root_offset"] = [round(x, 6) for x in k["root"]]
        if any(k["rot"]):
            entry["root_rotation_deg"] = list(k["rot"])
        entry["joints_deg"] = {n: round(v, 6) for n, v in sorted(joints.items()) if abs(v) > 1e-9}
        if not entry["joints_deg"]:
            del entry["joints_deg"]
        out_keys.append(entry)
    doc = {
        "format": "kinedyn-keyframes/1",
        "name": name,
        "description": description + " Written by tools/make_actions.py.",
        "t_init": t_init,
        "t_term": t_term,
        "constraints": constraints,
        "keys": out_keys,
    }
    path = pathlib.Path("data/actions") / (name + ".json")
    path.write_text(json.dumps(doc, indent=1) + "\n")
    print("wrote", path)


# The fists-up guard the punches start from and return to (degrees).
GUARD = {
    "r_shoulder_x": -30,
    "r_elbow_x": -105,
    "r_shoulder_z": -8,
    "l_shoulder_x": -35,
    "l_elbow_x": -110,
    "l_shoulder_z": 8,
}


def limb_constraints(T, right_foot=None, left_foot=None):
    """The constraint timelines (3.3) of an action T long: the root spatial and the hands angular
    throughout; each foot supporting throughout unless its timeline is given."""
    return {
        "root": [[0.0, T, "spatial"]],
        "right_foot": right_foot or [[0.0, T, "supporting"]],
        "left_foot": left_foot or [[0.0, T, "supporting"]],
        "right_hand": [[0.0, T, "angular"]],
        "left_hand": [[0.0, T, "angular"]],
    }


def step(name, d, description):
    """The left foot steps by d (m, +forward), then the right foot joins it.

    Balance (2.5 moves the ZMP only so far): the kinematic ZMP stays within 5 cm of the stance
    sole (the touchdown frames; tools/check_action_balance.py; the 1.8 s steps before session 7
    left it by 23-39 cm).  The pelvis shifts the weight onto a foot in double support,
    slowly enough that its sideways deceleration does not carry the ZMP past the sole's outer
    edge, and rests over that sole before the other foot lifts; the pelvis travels forward or
    back in double support only."""
    s = 1.0 if d > 0 else -1.0
    arm = {"r_shoulder_x": -12 * s, "l_shoulder_x": 8 * s, "r_elbow_x": -12, "l_elbow_x": -12}
    arm2 = {"r_shoulder_x": 6 * s, "l_shoulder_x": -10 * s, "r_elbow_x": -12, "l_elbow_x": -12}
    over = 0.11  # m: the pelvis that puts the centre of mass over the stance sole's middle
    mid = 0.05 if d < 0 else 0.03  # m ahead of the stance ankle (the sole: -0.05 … 0.21)
    y = -0.09  # low enough for the legs to reach both feet a step apart
    shift, hold, swing, transfer, settle = 27, 6, 18, 30, 27  # frames
    t1 = shift
    t2 = t1 + hold
    t3 = t2 + swing
    t4 = t3 + transfer
    t5 = t4 + hold
    t6 = t5 + swing
    T = t6 + settle
    ahead = (HIP_X, ANKLE_H, d)
    keys = [
        key(0.0),
        key(F(t1), root=(-over, y, mid)),
        key(F(t2), root=(-over, y, mid)),
        key(F(t2 + swing // 2), root=(-over, y, mid), left=(HIP_X, 0.14, 0.5 * d, 0), joints=arm),
        key(F(t3), root=(-over, y, mid), left=ahead),
        key(F(t4), root=(over, y, d + mid), left=ahead),
        key(F(t5), root=(over, y, d + mid), left=ahead),
        key(
            F(t5 + swing // 2),
            root=(over, y, d + mid),
            left=ahead,
            right=(R_SIDE * HIP_X, 0.14, 0.5 * d, 0),
            joints=arm2,
        ),
        key(F(t6), root=(over, y, d + mid), left=ahead, right=(R_SIDE * HIP_X, ANKLE_H, d)),
        key(F(T), root=(0.0, 0.0, d), left=ahead, right=(R_SIDE * HIP_X, ANKLE_H, d)),
    ]
    T = F(T)
    constraints = limb_constraints(
        T,
        right_foot=[[0.0, F(t5), "supporting"], [F(t5), F(t6), "spatial"], [F(t6), T, "supporting"]],
        left_foot=[[0.0, F(t2), "supporting"], [F(t2), F(t3), "spatial"], [F(t3), T, "supporting"]],
    )
    write(name, description, keys, constraints)


def punch():
    guard = dict(GUARD)
    hit = dict(guard)
    hit.update(
        {
            "r_shoulder_x": -88,
            "r_elbow_x": -4,
            "r_shoulder_z": 4,
            "r_shoulder_y": 0,
            "waist_y": 22,
            "chest_y": 12,
            "neck_y": -20,
        }
    )
    keys = [
        key(0.0),
        key(0.35, root=(0.0, -0.03, 0.0), joints=guard),
        key(0.6, root=(0.0, -0.04, 0.05), joints=hit),
        key(0.75, root=(0.0, -0.04, 0.05), joints=hit),
        key(1.05, root=(0.0, -0.03, 0.0), joints=guard),
        key(1.4),
    ]
    T = 1.4
    constraints = limb_constraints(T)
    write(
        "punch",
        "A right straight punch from a guard, both feet on the ground (dissertation 3.6: the punch "
        "of the two-figure experiments; the fist is at its farthest, about 0.6 m ahead of the pelvis, "
        "from 0.6 to 0.75 s).",
        keys,
        constraints,
    )


def lunge_punch():
    """A right straight punch to the body with the pelvis driving into it: the punch of the
    two-figure sweep (dissertation 3.6, `kinedyn scenario fight`; docs/reactions.md, session 9).

    The jab and the punch hit with the arm alone and the body standing still, so a hit that moves
    the struck figure's pelvis into eqs. 3.6/3.9 would push the striker back as hard (the contact's
    impulse is equal and opposite) and topple it first.  Here the pelvis travels 10 cm forward
    and 7 cm down (knees bending) while the arm extends, 0.28 m/s when the fist lands, so the
    body's mass is behind the fist (with the striking chain braced at impact,
    ImpactSupport::strike_impedance) and the lowered shoulder aims the fist at the abdomen and
    the top of the pelvis.  Both feet stay on the ground; the trunk does not lean (a forward lean
    of the waist tipped the figure over under dynamic control); the arm extends over 0.4 s, as
    slow as the jab's, so the striker keeps its balance under dynamic control when it strikes
    nothing (kinedyn scenario fight at 3 m: pelvis <= 0.3 m/s, no reaction)."""
    guard = dict(GUARD)
    hit = dict(guard)
    hit.update(
        {
            "r_shoulder_x": -85,
            "r_elbow_x": -4,
            "r_shoulder_z": 4,
            "waist_y": 22,
            "chest_y": 11,
            "neck_y": -22,
        }
    )
    drive = (0.0, -0.07, 0.10)
    keys = [
        key(0.0),
        key(0.4, root=(0.0, -0.035, 0.0), joints=guard),
        key(0.8, root=drive, joints=hit),
        key(1.0, root=drive, joints=hit),
        key(1.6, root=(0.0, -0.035, 0.0), joints=guard),
        key(2.2),
    ]
    T = 2.2
    constraints = limb_constraints(T)
    write(
        "lunge_punch",
        "A right straight punch to the body, the pelvis driving 10 cm forward and 7 cm down into it "
        "(guard at 0.4 s, the fist at its farthest, about 0.7 m ahead of the standing pelvis, from "
        "0.8 to 1.0 s, back to still at 2.2 s); both feet on the ground.  The punch of the "
        "two-figure sweep (dissertation 3.6, kinedyn scenario fight; docs/reactions.md).",
        keys,
        constraints,
    )


def kick():
    """A left front kick on the right foot.  As for the steps (step()): the pelvis shifts the
    weight onto the right sole in double support and rests over it before the left foot lifts,
    the knee rises, the shank extends (to 0.55 m high, 0.45 m ahead) and comes back, and the
    weight goes back in double support.  The kinematic ZMP leaves the stance sole by 14 cm at
    the end of the extension (80 cm for the kick before session 7); the dynamic control holds
    the rest (tools/check_action_balance.py)."""
    guard = {
        "r_shoulder_x": -25,
        "r_elbow_x": -95,
        "l_shoulder_x": -25,
        "l_elbow_x": -95,
        "r_shoulder_z": -15,
        "l_shoulder_z": 15,
    }
    lean = dict(guard)
    lean.update({"waist_x": -6, "chest_x": -4})
    over, y, z = 0.11, -0.05, 0.04  # the pelvis over the right sole's middle
    shift, hold, lift, extend, back, down, settle = 27, 6, 12, 9, 9, 12, 27  # frames
    t1 = shift
    t2 = t1 + hold
    t3 = t2 + lift
    t4 = t3 + extend
    t5 = t4 + back
    t6 = t5 + down
    t7 = t6 + hold
    T = t7 + settle
    stance = (-over, y, z)
    knee_up = (HIP_X - 0.02, 0.40, 0.18, 45)
    keys = [
        key(0.0),
        key(F(t1), root=stance, joints=guard),
        key(F(t2), root=stance, joints=guard),
        key(F(t3), root=stance, left=knee_up, joints=guard),
        key(F(t4), root=stance, rot=(-6, 0, 0), left=(HIP_X - 0.02, 0.55, 0.45, 20), joints=lean),
        key(F(t5), root=stance, left=knee_up, joints=guard),
        key(F(t6), root=stance, joints=guard),
        key(F(t7), root=stance, joints=guard),
        key(F(T)),
    ]
    T = F(T)
    constraints = limb_constraints(
        T, left_foot=[[0.0, F(t2), "supporting"], [F(t2), F(t6), "spatial"], [F(t6), T, "supporting"]]
    )
    write(
        "kick",
        "A left front kick on the right foot, the left foot back where it started (dissertation 3.6 and "
        "Figure 3.8: the kick moves the left foot).",
        keys,
        constraints,
    )


if __name__ == "__main__":
    step(
        "step_forward",
        0.30,
        "The left foot steps 0.30 m forward, then the right foot joins it; the pelvis ends "
        "0.30 m ahead in the still posture (dissertation 3.6, Figure 3.8 (a)).",
    )
    step(
        "step_back",
        -0.25,
        "The left foot steps 0.25 m back, then the right foot joins it; the pelvis ends "
        "0.25 m behind in the still posture.",
    )
    punch()
    lunge_punch()
    kick()

"""The experiments of dissertation 3.6 through the in-process World (kinedyn scenario fight /
transition): well-formed metrics from a short run."""

import json
import math

import pytest

from kinedyn import cli

ALLOWED = {"dynamic_control_only", "protective_step", "fall"}


def test_fight_writes_well_formed_metrics_and_strip(tmp_path):
    out = tmp_path / "fight"
    assert cli.main(["scenario", "fight", "--distance", "1.5", "--frames", "12", "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["outcome"] in ALLOWED
    # 1.5 m apart the punch cannot reach: dynamic control only, no collision.
    assert m["outcome"] == "dynamic_control_only"
    assert m["collision_impulse_ns"] == 0.0
    assert m["frames"] == 12
    for key in ("max_root_speed", "max_root_accel"):
        assert math.isfinite(m[key]) and m[key] >= 0.0
    assert m["max_root_speed"] < 0.5  # the left figure stands still
    for e in m["events"]:
        assert set(e) == {"tick", "character", "kind", "detail"}
        assert e["character"] in ("left", "right")
    assert {"kind": "action_started", "detail": "lunge_punch", "character": "right", "tick": 0} in m["events"]
    assert (out / "strip.png").stat().st_size > 1000


@pytest.mark.parametrize(
    "distance, outcome, first_hit_ns, max_speed",
    # The default lunge_punch against a still figure, 90 frames (docs/reactions.md, session 9):
    # 0.625 m: the fist lands early in its extension, 20.4 N·s on the contacts' first ticks,
    # the struck pelvis at 0.37 m/s (eq. 3.6 needs 0.5): dynamic control alone (Figure 3.6);
    # 0.67 m: 29.6 N·s, a step with the right foot that tips over backward: a fall;
    # 0.715 m: 28.1 N·s, pelvis 0.55 m/s with 17 m/s², a step with the left foot, still
    # standing at the end (Figure 3.7 (a)).  The striker keeps its balance in all three.
    [
        (0.625, "dynamic_control_only", 20.4, (0.32, 0.5)),
        (0.67, "fall", 29.6, (1.0, 10.0)),
        (0.715, "protective_step", 28.1, (0.5, 1.0)),
    ],
)
def test_fight_sweep_gives_all_three_outcomes(distance, outcome, first_hit_ns, max_speed):
    from kinedyn.scenario_fight import fight_metrics, run_fight

    _, run = run_fight(distance=distance, frames=90)
    m = fight_metrics(run, distance, "lunge_punch")
    assert m["outcome"] == outcome
    assert m["right_outcome"] == "dynamic_control_only"
    assert m["first_contact_impulse_ns"] == pytest.approx(first_hit_ns, abs=1.0)
    # The struck pelvis's largest |ṗ| (eqs. 3.6/3.9: 0.5 and 1 m/s): under the step's band, in
    # it, and a falling figure's.
    assert max_speed[0] < m["max_root_speed"] < max_speed[1]
    left = [e["detail"] for e in m["events"] if e["character"] == "left" and e["kind"] == "reaction_started"]
    steps = [d for d in left if d.startswith("protective_step")]
    falls = [d for d in left if d.startswith("fall")]
    # The reactions come from the punch's contacts alone (no scripted impulse), after the hit.
    assert not [e for e in run["events"] if e["kind"] == "impulse_received"]
    if outcome == "dynamic_control_only":
        assert not steps and not falls
    elif outcome == "protective_step":
        assert len(steps) == 1 and not falls
    else:
        assert falls


def test_fight_rejects_bad_input(tmp_path):
    from kinedyn.cli import CliError
    from kinedyn.scenario_fight import run_fight

    with pytest.raises(CliError):
        run_fight(distance=-1.0, frames=5)
    with pytest.raises(CliError):
        run_fight(distance=1.0, frames=0)
    with pytest.raises(ValueError, match="no action 'no_such_punch'"):
        run_fight(distance=1.0, punch="no_such_punch", frames=5)


def test_outcome_is_the_left_figures_first_reactions():
    from kinedyn.scenario_fight import outcome_of

    ev = [
        {"figure": 1, "kind": "reaction_started", "detail": "fall forward"},
        {"figure": 0, "kind": "reaction_started", "detail": "protective_step left"},
    ]
    assert outcome_of(ev) == "protective_step"
    ev.append({"figure": 0, "kind": "reaction_started", "detail": "fall backward"})
    assert outcome_of(ev) == "fall"
    assert outcome_of([]) == "dynamic_control_only"


def test_transition_writes_well_formed_metrics(tmp_path):
    out = tmp_path / "transition"
    args = [
        "scenario",
        "transition",
        "--mode",
        "blend",
        "--frames",
        "20",
        "--impulse",
        "0",
        "--out",
        str(out),
    ]
    assert cli.main(args) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["mode"] == "blend"
    assert m["frames"] == 20
    assert math.isfinite(m["foot_slide_cm"]) and m["foot_slide_cm"] < 1.0  # standing still
    assert math.isfinite(m["max_joint_velocity_jump_deg_s"])
    assert m["rejected"] == []
    assert (out / "strip.png").stat().st_size > 1000


def test_support_margin_is_signed_distance_to_the_polygon():
    from kinedyn.world_scene import support_margin

    square = [(0.0, 0.0, 0.0), (0.2, 0.0, 0.0), (0.2, 0.0, 0.3), (0.0, 0.0, 0.3)]
    assert support_margin((0.05, 0.0, 0.15), square) == pytest.approx(0.05)
    assert support_margin((0.1, 0.0, 0.29), square) == pytest.approx(0.01)
    assert support_margin((0.1, 0.0, -0.04), square) == pytest.approx(-0.04)
    assert math.isnan(support_margin((0.0, 0.0, 0.0), []))


def test_fight_counts_every_tick_of_the_punchs_contacts():
    # 0.5 m apart the jab's fist and forearm rest on the left figure's chest and head for some
    # ticks: the persisting contacts push on after the first tick (measured 10.0 N·s in all,
    # 3.6 N·s on the contacts' first ticks, with the hand alone striking on free joints, as
    # before session 9 made the braced striking arm the default; docs/reactions.md).
    from kinedyn.scenario_fight import fight_metrics, run_fight

    _, run = run_fight(distance=0.5, punch="jab", frames=40, world_options={"strike_impedance": 0.0})
    m = fight_metrics(run, 0.5, "jab")
    assert 0.0 < m["first_contact_impulse_ns"] < m["collision_impulse_ns"]
    assert 5.0 < m["collision_impulse_ns"] < 15.0
    assert m["first_contact_impulse_ns"] < 6.0
    assert math.isfinite(m["min_zmp_margin_m"])


@pytest.mark.parametrize(
    "mode, kick_start, kick_end, slide_cm",
    # Measured (session 8, 330 frames, no push): the kick is reached and plays to its end on
    # the figure's feet; foot_slide_cm 0.61 (blend) and 0.49 (connect).
    [("blend", 180, 288, 0.61), ("connect", 211, 321, 0.49)],
)
def test_transition_without_the_push_continues_into_the_kick(tmp_path, mode, kick_start, kick_end, slide_cm):
    out = tmp_path / mode
    assert cli.main(["scenario", "transition", "--mode", mode, "--impulse", "0", "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["frames"] == 330
    assert m["reached_kick"] is True
    assert m["rejected"] == []
    assert m["foot_slide_cm"] == pytest.approx(slide_cm, abs=0.05)
    assert m["foot_slide_cm"] < 1.0
    kinds = [(e["tick"], e["kind"], e["detail"]) for e in m["events"]]
    assert (kick_start, "action_started", "kick") in kinds
    assert (kick_end, "action_finished", "kick") in kinds
    assert not [k for k in kinds if k[1] in ("reaction_started", "fell")]

"""`kinedyn actions list` and the synthesizer bindings (dissertation 3.3, 3.4), through the real
CLI and core."""

from conftest import MOCAP, REPO, run_cli, run_cli_json
from kinedyn import core

BUILT_IN = ["still", "step_forward", "step_back", "punch", "jab", "lunge_punch", "kick", "squat"]
MOCAP_ACTIONS = [
    "games105_idle",
    "games105_walk",
    "deepmimic_walk",
    "deepmimic_punch",
    "deepmimic_kick",
    "deepmimic_getup_faceup",
    "deepmimic_getup_facedown",
]


def test_actions_list_json_has_the_shipped_actions():
    out = run_cli_json("actions", "list", "--json")
    actions = {a["name"]: a for a in out["actions"]}
    for name in BUILT_IN + MOCAP_ACTIONS:
        assert name in actions, name
        a = actions[name]
        assert a["fits"], a
        assert a["t_total"] > 0 and 0 <= a["t_init"] <= a["t_total"] and 0 <= a["t_term"] <= a["t_total"]
        assert set(a["start"]) == {"root", "right_foot", "left_foot", "right_hand", "left_hand"}
    # The built-in actions start and end in the still posture's constraints.
    for name in BUILT_IN:
        assert actions[name]["start"] == actions["still"]["start"], name
        assert actions[name]["end"] == actions["still"]["end"], name
    assert actions["still"]["start"]["right_foot"] == "supporting"
    assert actions["step_forward"]["source"] == "actions"
    assert actions["games105_idle"]["source"] == "clips"
    # The get-up actions start lying down: the root is supported.
    assert actions["deepmimic_getup_faceup"]["start"]["root"] == "supporting"
    names = [a["name"] for a in out["actions"]]
    assert names == sorted(names)


def test_actions_list_text_and_added_files(tmp_path):
    text = run_cli("actions", "list").stdout
    assert "step_forward" in text and "Ttotal" in text
    extra = tmp_path / "my_squat.json"
    extra.write_text((REPO / "data/actions/squat.json").read_text())
    out = run_cli_json("actions", "list", "--json", "--add", extra, "--add", MOCAP / "games105" / "idle.bvh")
    names = {a["name"]: a for a in out["actions"]}
    assert names["my_squat"]["source"] == "actions"
    assert names["idle"]["source"] == "upload"


def test_actions_list_bad_added_file_is_a_clear_error(tmp_path):
    bad = tmp_path / "broken.json"
    bad.write_text('{"format": "kinedyn-keyframes/1"')
    proc = run_cli("actions", "list", "--add", bad, check=False)
    assert proc.returncode == 2
    assert "broken.json" in proc.stderr and "Traceback" not in proc.stderr


def test_synthesizer_binding_chains_actions():
    model = core.Model.load(str(REPO / "data/models/humanoid.json"), 0.0, 0.0)
    lib = core.ActionLibrary.load(str(REPO / "data"), model)
    s = core.Synthesizer(lib, "still")
    assert s.current == "still"
    assert s.request("step_forward", "blend")["accepted"]
    d = s.request("deepmimic_getup_faceup", "connect")
    assert not d["accepted"] and d["reason"] == "root_mismatch"
    d = s.request("nothing_like_it", "blend")
    assert not d["accepted"] and d["reason"] == "unknown_action"
    events = []
    for _ in range(240):  # still (2 s, its last 0.3 s blended), then the 4.4 s step
        events += s.step()
    kinds = [(e["kind"], e["action"]) for e in events]
    assert ("action_started", "step_forward") in kinds
    assert ("action_finished", "step_forward") in kinds
    posture = s.sample()
    assert abs(posture["root_position"][2] - 0.30) < 1e-3
    assert posture["constraints"]["left_foot"] == "supporting"

"""Seed corpora for the fuzz targets (make fuzz; fuzz/README.md), from the shipped files.

Long motions are cut to a few frames (libFuzzer mutates small inputs far faster, and a cut file
is still a valid file of its format); everything else is copied as shipped.  The request
layer's seeds come from fuzz_request_seeds, built with the targets.

    python3 tools/fuzz_seeds.py --out build-fuzz/corpus --request-seeds build-fuzz/fuzz_request_seeds
"""

from __future__ import annotations

import argparse
import json
import pathlib
import re
import subprocess

REPO = pathlib.Path(__file__).resolve().parent.parent
DATA = REPO / "data"
FIXTURES = REPO / "tests" / "fixtures" / "bvh"
FRAMES = 4


def cut_bvh(text: str, frames: int = FRAMES) -> str:
    """The hierarchy and the first `frames` frames of the motion."""
    head, sep, motion = text.partition("MOTION")
    if not sep:
        return text
    lines = motion.strip().splitlines()
    out = [ln for ln in lines[:2]]  # "Frames: N", "Frame Time: T"
    body = [ln for ln in lines[2:] if ln.strip()][:frames]
    out[0] = re.sub(r"\d+", str(len(body)), out[0], count=1)
    return head + "MOTION\n" + "\n".join(out + body) + "\n"


def cut_deepmimic(text: str, frames: int = FRAMES) -> str:
    d = json.loads(text)
    d["Frames"] = d["Frames"][:frames]
    return json.dumps(d, separators=(",", ":"))


def cut_clip(text: str, frames: int = FRAMES + 1) -> str:
    d = json.loads(text)
    n = min(frames, d["frame_count"])
    for key in ("root_position", "root_orientation", "joint_angles"):
        d[key] = d[key][:n]
    d["frame_count"] = n
    total = (n - 1) * d["frame_time"]
    d["t_total"] = total
    d["t_init"] = d["t_term"] = min(d["t_init"], d["t_term"], total / 3)
    for part, intervals in d["constraints"].items():
        kept = []
        for iv in intervals:
            if iv["begin"] < total:
                kept.append(dict(iv, end=min(iv["end"], total)))
        kept[-1]["end"] = total
        d["constraints"][part] = kept
    return json.dumps(d, separators=(",", ":"))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True, type=pathlib.Path)
    p.add_argument("--request-seeds", type=pathlib.Path, help="the fuzz_request_seeds binary")
    args = p.parse_args()

    def put(target: str, name: str, content: str | bytes) -> None:
        d = args.out / target
        d.mkdir(parents=True, exist_ok=True)
        data = content.encode() if isinstance(content, str) else content
        (d / name).write_bytes(data)

    for f in sorted((DATA / "mocap").rglob("*.bvh")):
        put("bvh", f.name, cut_bvh(f.read_text()))
    for f in sorted(FIXTURES.glob("*.bvh")):
        put("bvh", "fixture_" + f.name, f.read_bytes())
    character = DATA / "mocap" / "deepmimic" / "humanoid3d_character.txt"
    put("deepmimic_character", character.name, character.read_bytes())
    for f in sorted((DATA / "mocap" / "deepmimic").glob("*.txt")):
        if f != character:
            put("deepmimic_motion", f.name, cut_deepmimic(f.read_text()))
    for f in sorted(FIXTURES.glob("deepmimic_*.txt")):
        put("deepmimic_motion", "fixture_" + f.name, f.read_bytes())
    for f in sorted((DATA / "models").glob("*.json")):
        put("model_json", f.name, f.read_bytes())
    for f in sorted((DATA / "actions").glob("*.json")):
        put("keyframed_action", f.name, f.read_bytes())
    for f in sorted((DATA / "clips").glob("*.clip.json")):
        put("clip_json", f.name, cut_clip(f.read_text()))
    for f in sorted((DATA / "garments").glob("*.obj")):
        put("obj_garment", f.name, f.read_bytes())
    for f in sorted((DATA / "retarget").glob("*.json")):
        put("retarget_map", f.name, f.read_bytes())
    if args.request_seeds:
        (args.out / "requests").mkdir(parents=True, exist_ok=True)
        subprocess.run([str(args.request_seeds), str(args.out / "requests")], check=True)


if __name__ == "__main__":
    main()

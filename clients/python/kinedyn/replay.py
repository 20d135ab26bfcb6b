"""Replaying a command log of `kinedyn-server --record FILE` (docs/RELIABILITY.md, "Record and
replay"): the C++ kinedyn-replay re-runs it without the network and writes every world's frames,
OUT/world-<id>.frames, each frame a uint32 little-endian length and the serialized
kinedyn.v1.Frame, in tick order from tick 1."""

from __future__ import annotations

import hashlib
import json
import os
import pathlib
import shutil
import struct
import subprocess

from kinedyn.server_process import server_binary


class ReplayError(Exception):
    """A log kinedyn-replay rejects (truncated, corrupt, or naming data that is gone)."""


def replay_binary() -> pathlib.Path:
    """$KINEDYN_REPLAY_BIN, else kinedyn-replay next to the server binary, else on PATH."""
    if os.environ.get("KINEDYN_REPLAY_BIN"):
        return pathlib.Path(os.environ["KINEDYN_REPLAY_BIN"])
    candidate = server_binary().parent / "kinedyn-replay"
    if candidate.exists():
        return candidate
    found = shutil.which("kinedyn-replay")
    return pathlib.Path(found) if found else candidate


def run_replay(
    log,
    out,
    threads: int = 1,
    encoding: str = "full",
    cloth: str = "tessellated",
    diagnostics: bool = False,
    partial: bool = False,
    data_dir=None,
) -> dict:
    """Runs kinedyn-replay; returns its summary with each world's frame file's sha256."""
    binary = replay_binary()
    if not binary.exists():
        raise FileNotFoundError(f"{binary}: kinedyn-replay is not built (run `make build`)")
    cmd = [str(binary), str(log), "--out", str(out), "--threads", str(threads), "--encoding", encoding,
           "--cloth", cloth]  # fmt: skip
    if diagnostics:
        cmd.append("--diagnostics")
    if partial:
        cmd.append("--partial")
    if data_dir:
        cmd += ["--data-dir", str(data_dir)]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        message = proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else f"exit {proc.returncode}"
        raise ReplayError(message.removeprefix("kinedyn-replay: error: "))
    summary = json.loads(proc.stdout)
    for w in summary["worlds"]:
        w["sha256"] = hashlib.sha256(pathlib.Path(w["file"]).read_bytes()).hexdigest()
    return summary


def read_frame_file(path) -> list[bytes]:
    """The serialized frames of one world-<id>.frames file, in order (frame k is tick k + 1)."""
    data = pathlib.Path(path).read_bytes()
    frames, at = [], 0
    while at < len(data):
        if at + 4 > len(data):
            raise ReplayError(f"{path}: truncated at byte {at}")
        (n,) = struct.unpack_from("<I", data, at)
        if at + 4 + n > len(data):
            raise ReplayError(f"{path}: truncated at byte {at}")
        frames.append(data[at + 4 : at + 4 + n])
        at += 4 + n
    return frames

"""Shared pytest fixtures: repository paths and running the real `kinedyn` CLI."""

import json
import os
import pathlib
import subprocess
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
MOCAP = REPO / "data" / "mocap"
FIXTURES = REPO / "tests" / "fixtures"


def run_cli(*args, stdin=None, check=True, timeout=300):
    """Runs `python -m kinedyn ARGS` and returns the CompletedProcess (text mode)."""
    proc = subprocess.run(
        [sys.executable, "-m", "kinedyn", *map(str, args)],
        input=stdin,
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=REPO,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )
    if check and proc.returncode != 0:
        raise AssertionError(f"kinedyn {' '.join(map(str, args))} failed ({proc.returncode}):\n{proc.stderr}")
    return proc


def run_cli_json(*args, stdin=None):
    return json.loads(run_cli(*args, stdin=stdin).stdout)


@pytest.fixture(scope="session")
def repo():
    return REPO


@pytest.fixture(scope="module")
def server():
    """The real kinedyn-server on an ephemeral loopback port, without the request-rate limit (the
    tests send bursts); a module that needs other flags defines its own `server`."""
    from kinedyn.server_process import LocalServer, server_binary

    if not server_binary().exists():
        pytest.fail(f"{server_binary()} not built (run `make build`, or set KINEDYN_BUILD_DIR)")
    s = LocalServer("--max-request-rate", 100000, "--max-request-burst", 100000)
    yield s
    s.stop()

"""What fuzz_requests (fuzz/README.md) found in the request layer, each pinned against the real
`kinedyn-server` on an ephemeral loopback port through the real Python client: the answer the
server now gives to the input that once failed (fuzz/regressions/requests/ holds the inputs)."""

import numpy as np
import pytest

from kinedyn.client import connect
from kinedyn.server_process import LocalServer


@pytest.fixture(scope="module")
def server():
    s = LocalServer()
    yield s
    s.stop()


@pytest.fixture
def client(server):
    c = connect(server.address, name="regressions", reconnect=None)
    yield c
    c.close()


@pytest.mark.parametrize("garment, particles", [("cape", 56), ("apron", 30)])
def test_the_shipped_obj_garments_can_be_worn(client, garment, particles):
    # Found by the seed `two_sessions`: Spawn answered INTERNAL "cloth 'cape': particle 50 (mass
    # 0.466591 g) is too light for k_elastic 8 N/m with 3 euler substeps (ω h = 2.06 > 2)"; the
    # apron the same (2.09).  The garment now gets the substeps it needs (4).
    w = client.create_world(f"wear-{garment}").world_id
    cid = client.spawn(w, (0.0, 0.0, 0.0), 0.0, "humanoid", garment).character_id
    frames = client.frames(w, [cid], cloth="COARSE")
    first = None
    for f in frames:
        if f.garments:
            first = first or f
            if f.tick >= first.tick + 15:  # half a second of cloth
                break
    frames.cancel()
    g = f.garments[0]
    assert (g.character_id, g.garment, len(g.positions)) == (cid, garment, particles)
    assert np.isfinite(g.positions).all()
    # Hanging from the body: within a metre of the pelvis, above the floor.
    root, _ = f.pose_of(cid)
    assert np.linalg.norm(g.positions - root, axis=1).max() < 1.0
    assert g.positions[:, 1].min() > 0.0
    assert client.get_stats(w).worlds[0].garments == 1

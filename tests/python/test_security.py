"""The security model (docs/RELIABILITY.md, "Security") against the real `kinedyn-server` on an
ephemeral loopback port, through the real Python client (kinedyn.client): TLS with a
certificate signed by a CA made in the test, the shared secret, session tokens, isolation of
sessions, and the per-client session cap.
"""

import re
import shutil
import subprocess

import grpc
import pytest

from conftest import REPO, run_cli_json
from kinedyn._proto.v1 import animation_pb2_grpc, session_pb2, worlds_pb2
from kinedyn.client import KinedynError, connect
from kinedyn.server_process import LocalServer

SECRET = "studio-backend-7f3a91c2"

pytestmark = pytest.mark.skipif(shutil.which("openssl") is None, reason="needs the openssl command")


@pytest.fixture(scope="module")
def data_dir(tmp_path_factory):
    """The shipped model, the still posture and one more action: enough to spawn and act."""
    d = tmp_path_factory.mktemp("security_data")
    shutil.copytree(REPO / "data" / "models", d / "models")
    (d / "actions").mkdir()
    for name in ("still.json", "squat.json"):
        shutil.copy(REPO / "data" / "actions" / name, d / "actions")
    (d / "clips").mkdir()
    return d


def openssl(*args):
    subprocess.run(["openssl", *map(str, args)], check=True, capture_output=True, timeout=60)


def make_ca(d, name):
    key, cert = d / f"{name}.key", d / f"{name}.pem"
    openssl("req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1", "-subj", f"/CN={name}",
            "-keyout", key, "-out", cert)  # fmt: skip
    return key, cert


@pytest.fixture(scope="module")
def pki(tmp_path_factory):
    """A CA, a server certificate it signed (for 127.0.0.1 and localhost), and another CA."""
    d = tmp_path_factory.mktemp("pki")
    ca_key, ca_cert = make_ca(d, "kinedyn-test-ca")
    _, other_ca = make_ca(d, "someone-else")
    key, csr, cert = d / "server.key", d / "server.csr", d / "server.pem"
    openssl("req", "-newkey", "rsa:2048", "-nodes", "-subj", "/CN=localhost", "-keyout", key, "-out", csr)
    ext = d / "san.ext"
    ext.write_text("subjectAltName=IP:127.0.0.1,DNS:localhost\n")
    openssl("x509", "-req", "-in", csr, "-CA", ca_cert, "-CAkey", ca_key, "-CAcreateserial", "-days", "1",
            "-extfile", ext, "-out", cert)  # fmt: skip
    secret = d / "secret"
    secret.write_text(SECRET + "\n")
    return {"ca": ca_cert, "other_ca": other_ca, "cert": cert, "key": key, "secret": secret}


@pytest.fixture(scope="module")
def tls_server(data_dir, pki):
    s = LocalServer("--data-dir", data_dir, "--tls-cert", pki["cert"], "--tls-key", pki["key"],
                    "--auth-secret-file", pki["secret"])  # fmt: skip
    yield s
    s.stop()


@pytest.fixture(scope="module")
def server(data_dir):
    s = LocalServer("--data-dir", data_dir)
    yield s
    s.stop()


def refused(fn, *args, **kw):
    with pytest.raises(KinedynError) as info:
        fn(*args, **kw)
    return info.value


# ---- TLS and the secret --------------------------------------------------------------------


def test_tls_with_a_ca_signed_certificate(tls_server, pki):
    ca = pki["ca"].read_bytes()
    for address in (tls_server.address, f"localhost:{tls_server.port}"):
        with connect(address, secret=SECRET, root_certificates=ca, name="tls") as c:
            world = c.create_world("tls").world_id
            me = c.spawn(world, (0, 0, 0)).character_id
            stream = c.frames(world, timeout=20)
            frame = next(f for f, _ in zip(stream, range(60)) if f.character_count)
            assert frame.world_id == world and frame.pose_of(me)[0][1] >= 0.0


def test_tls_refuses_an_untrusted_certificate_and_plaintext(tls_server, pki):
    e = refused(connect, tls_server.address, secret=SECRET, root_certificates=pki["other_ca"].read_bytes(),
                timeout=5)  # fmt: skip
    assert e.code == grpc.StatusCode.UNAVAILABLE
    e = refused(connect, tls_server.address, secret=SECRET, timeout=5)  # plaintext to a TLS port
    assert e.code == grpc.StatusCode.UNAVAILABLE


def test_the_secret_is_required_when_configured(tls_server, pki):
    ca = pki["ca"].read_bytes()
    e = refused(connect, tls_server.address, root_certificates=ca)
    assert e.code == grpc.StatusCode.UNAUTHENTICATED and e.message == "secret: this server requires a secret"
    for wrong in ("guess", SECRET[:-1], SECRET + "x", SECRET.upper(), " " + SECRET):
        e = refused(connect, tls_server.address, secret=wrong, root_certificates=ca)
        assert e.code == grpc.StatusCode.UNAUTHENTICATED and e.message == "secret: wrong secret", wrong
    # Without OpenSession there is no token, and no other RPC answers without one.
    channel = grpc.secure_channel(tls_server.address, grpc.ssl_channel_credentials(ca))
    stub = animation_pb2_grpc.AnimationStub(channel)
    with pytest.raises(grpc.RpcError) as info:
        stub.ListWorlds(worlds_pb2.ListWorldsRequest(), metadata=(("authorization", "Bearer " + "0" * 32),),
                        timeout=5)  # fmt: skip
    assert info.value.code() == grpc.StatusCode.UNAUTHENTICATED
    channel.close()


def test_the_cli_client_connects_over_tls_with_a_ca_option(tls_server, pki, tmp_path):
    out = run_cli_json("client", "--server", tls_server.address, "--tls-ca", pki["ca"],
                       "--secret-file", pki["secret"], "--session", tmp_path / "s.json", "spawn")  # fmt: skip
    assert out["character"] > 0


# ---- tokens ----------------------------------------------------------------------------------


def test_session_tokens_are_128_random_bits(server):
    clients = [connect(server.address, name=f"t{i}") for i in range(100)]
    try:
        tokens = [c.session.token for c in clients]
    finally:
        for c in clients:
            c.close()
    assert all(re.fullmatch(r"[0-9a-f]{32}", t) for t in tokens)
    assert len(set(tokens)) == len(tokens)
    bits = [[(int(t, 16) >> k) & 1 for k in range(128)] for t in tokens]
    ones = sum(map(sum, bits))
    # 12,800 fair bits: the share of ones is 0.5 ± 0.0044 (1 sigma); each bit position over 100
    # tokens 50 ± 5 (bounds at 6 sigma).  Counters, clocks or session ids in a token fail these.
    assert 0.47 < ones / (100 * 128) < 0.53
    assert all(20 < sum(b[k] for b in bits) < 80 for k in range(128))
    # Consecutive sessions share no more of a prefix than chance (1/16 per hex digit).
    shared = sum(a[:4] == b[:4] for a, b in zip(tokens, tokens[1:]))
    assert shared <= 2


def test_a_token_is_bound_to_its_session(server):
    a, b = connect(server.address, name="a"), connect(server.address, name="b")
    w = a.create_world("a").world_id
    stub = b.stub  # any channel: a token, not a connection, names the session

    def list_owned(token):
        r = stub.ListWorlds(worlds_pb2.ListWorldsRequest(), metadata=(("authorization", f"Bearer {token}"),),
                            timeout=5)  # fmt: skip
        return {x.world_id: x.owned for x in r.worlds}

    assert list_owned(a.session.token)[w] is True
    assert list_owned(b.session.token)[w] is False
    flipped = a.session.token[:-1] + ("0" if a.session.token[-1] != "0" else "1")
    for bad in (flipped, a.session.token.upper(), a.session.token + " ", str(a.session.session_id)):
        with pytest.raises(grpc.RpcError) as info:
            list_owned(bad)
        assert info.value.code() == grpc.StatusCode.UNAUTHENTICATED, bad
    old = a.session.token
    a.close()
    with pytest.raises(grpc.RpcError) as info:
        list_owned(old)
    assert info.value.code() == grpc.StatusCode.UNAUTHENTICATED
    assert w not in list_owned(b.session.token)  # a's world closed with a
    again = connect(server.address, name="a")
    assert again.session.token != old
    again.close()
    b.close()


# ---- isolation -------------------------------------------------------------------------------


def test_a_session_cannot_command_another_sessions_characters(server):
    owner, other = connect(server.address, name="owner-secret-name"), connect(server.address, name="other")
    w = owner.create_world("owned").world_id
    cid = owner.spawn(w, (0, 0, 0)).character_id
    for call in (
        lambda: other.despawn(cid),
        lambda: other.apply_impulse(cid, "head", (50, 0, 0)),
        lambda: other.apply_force(cid, "head", (50, 0, 0), 0.5),
        lambda: other.attach_load(cid, "right", 5.0),
        lambda: other.release_load(cid, "right"),
        lambda: other.request_action(cid, "squat", "BLEND", "IMMEDIATE"),
        lambda: other.close_world(w),
    ):
        e = refused(call)
        assert e.code == grpc.StatusCode.PERMISSION_DENIED and "belongs to another session" in e.message
    # The same through a Play stream joined to the owner's world.
    with other.play(w) as play:
        for name, kw in (
            ("despawn", {"character_id": cid}),
            ("apply_impulse", {"character_id": cid, "segment": "head", "impulse": (50, 0, 0)}),
            ("request_action", {"character_id": cid, "action": "squat"}),
        ):
            e = refused(getattr(play, name), **kw)
            assert e.code == grpc.StatusCode.PERMISSION_DENIED, name
    # Closing the other session touches nothing of the owner's.
    other.close()
    assert [x.characters for x in owner.list_worlds() if x.world_id == w] == [1]
    assert owner.apply_impulse(cid, "head", (1, 0, 0)) > 0
    owner.close()


def test_nothing_another_session_reads_carries_a_sessions_private_data(server):
    owner = connect(server.address, name="owner-private-label")
    other = connect(server.address, name="reader")
    w = owner.create_world("shared").world_id
    owner.spawn(w, (0, 0, 0))
    # Everything the reader can ask for about the world: listing, stats, frames, a Play stream.
    seen = [x.SerializeToString() for x in other.call("ListWorlds", worlds_pb2.ListWorldsRequest()).worlds]
    seen.append(other.get_stats().SerializeToString())
    seen.append(other.get_stats(w).SerializeToString())
    stream = other.frames(w, diagnostics=True, timeout=20)
    seen += [f.raw for f, _ in zip(stream, range(5))]
    with other.play(w, diagnostics=True) as play:
        seen.append(play.next_frame(timeout=10).raw)
    blob = b"".join(seen)
    assert owner.session.token.encode() not in blob
    assert b"owner-private-label" not in blob
    assert [x.owned for x in other.list_worlds() if x.world_id == w] == [False]
    owner.close()
    other.close()


# ---- limits ----------------------------------------------------------------------------------


def test_limits_cannot_be_bypassed_by_more_sessions_than_the_per_client_cap(data_dir):
    s = LocalServer("--data-dir", data_dir, "--max-sessions-per-client", 3, "--max-session-characters", 2)
    try:
        sessions = [connect(s.address, name=f"s{i}") for i in range(3)]
        w = sessions[0].create_world("crowd").world_id
        spawned = 0
        for i, c in enumerate(sessions):
            for k in range(3):
                try:
                    c.spawn(w, (2.0 * i, 0, 2.0 * k))
                    spawned += 1
                except KinedynError as e:
                    assert e.code == grpc.StatusCode.RESOURCE_EXHAUSTED
                    assert e.message.startswith("characters per session:")
        assert spawned == 3 * 2  # the cap times the per-session limit, no more
        e = refused(connect, s.address, name="one-more")
        assert e.code == grpc.StatusCode.RESOURCE_EXHAUSTED
        assert e.message == "sessions per client: 127.0.0.1 has 3 of 3"
        # The raw stub is refused the same way: the cap is the server's, not the client library's.
        with grpc.insecure_channel(s.address) as ch:
            with pytest.raises(grpc.RpcError) as info:
                animation_pb2_grpc.AnimationStub(ch).OpenSession(
                    session_pb2.OpenSessionRequest(client_name="raw"), timeout=5
                )
            assert info.value.code() == grpc.StatusCode.RESOURCE_EXHAUSTED
        sessions.pop().close()  # a closed session frees its place
        sessions.append(connect(s.address, name="later"))
        assert len(sessions) == 3
        for c in sessions:
            c.close()
    finally:
        s.stop()


def test_play_messages_use_the_session_of_the_stream(server):
    """A Play stream authenticates once; its commands act as that session, never as another."""
    owner, other = connect(server.address, name="o"), connect(server.address, name="x")
    w = owner.create_world("p").world_id
    cid = owner.spawn(w, (0, 0, 0)).character_id
    with other.play(w) as play:
        mine = play.spawn((2.0, 0.0, 0.0))
        assert mine.character_id != cid
    assert [x.characters for x in owner.list_worlds() if x.world_id == w] == [2]
    e = refused(owner.despawn, mine.character_id)
    assert e.code == grpc.StatusCode.PERMISSION_DENIED
    other.close()
    owner.close()

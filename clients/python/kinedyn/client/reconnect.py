"""Reconnecting after the server went away: the backoff policy and what a reconnect found.

A Client made by connect() reconnects when a call or a frame stream fails with UNAVAILABLE
(the server shut down, crashed, restarted, or the connection broke).  Each attempt opens a
fresh channel and asks the server whether it still knows the session's token:

- it does (the connection broke, the server stayed): the session, its worlds, characters and
  streams' worlds are all still there; frame streams resubscribe;
- it does not (UNAUTHENTICATED: the server restarted): a new session is opened.  Nothing of the
  old server survives a restart: sessions and tokens, worlds, characters, uploaded clips and
  subscriptions are all gone (a `--record` log keeps the commands, for `kinedyn replay`).  A
  frame stream resubscribes only if a world with the same id and name exists on the new server
  (someone re-created it); otherwise it raises WorldGoneError.

The server may also refuse the token outright (UNAUTHENTICATED) on a call or a stream: it
restarted while the client had nothing in flight (gRPC reconnected the channel by itself), or it
closed the session — idle for --session-idle-seconds (a client stopped in a debugger, a viewer
that stopped reading), or CloseSession from another holder of the token.  Then the client opens
a new session at once (with the same backoff while the server is unavailable); the old
session's characters and worlds are gone (closed with it), so frame streams resubscribe only to
worlds that still exist under the same id and name (another session's, or re-created), and a
call that needs the old session fails with SessionResetError (code UNAUTHENTICATED; the server
applied nothing of it).  Read-only calls, CreateWorld and UploadClip are sent again.  Streams
the client's own close() ended do not reconnect.

Attempts are spaced by exponential backoff with random jitter, bounded by `max_delay`, and the
client gives up (ServerLostError) after `max_elapsed` seconds or `max_attempts` attempts.
Every attempt is logged on the "kinedyn.client" logger (WARNING while failing, INFO once
back).  gRPC's own reconnect backoff (1 s growing to 120 s) is not used: the fresh channel of
each attempt connects at once.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import random

log = logging.getLogger("kinedyn.client")


@dataclasses.dataclass(frozen=True)
class Backoff:
    """When to try again: attempt k (0-based) waits min(max_delay, initial * multiplier**k),
    times a random factor in [1 - jitter, 1 + jitter]; the first attempt is immediate."""

    initial: float = 0.1  # s, the wait before the second attempt
    multiplier: float = 2.0
    max_delay: float = 5.0  # s, the longest wait between attempts
    jitter: float = 0.2  # fraction of each wait, either way
    max_elapsed: float | None = 30.0  # s after the failure; None: no time bound
    max_attempts: int | None = None  # None: no count bound
    attempt_timeout: float = 2.0  # s, the deadline of each attempt's calls

    def __post_init__(self):
        for name in ("initial", "max_delay", "attempt_timeout"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"reconnect.{name}: must be a finite number > 0, got {v!r}")
        if not (math.isfinite(self.multiplier) and self.multiplier >= 1.0):
            raise ValueError(f"reconnect.multiplier: must be >= 1, got {self.multiplier!r}")
        if not (0.0 <= self.jitter < 1.0):
            raise ValueError(f"reconnect.jitter: must be in [0, 1), got {self.jitter!r}")
        if self.max_elapsed is not None and not (math.isfinite(self.max_elapsed) and self.max_elapsed >= 0):
            raise ValueError(f"reconnect.max_elapsed: must be >= 0 or None, got {self.max_elapsed!r}")
        if self.max_attempts is not None and self.max_attempts < 1:
            raise ValueError(f"reconnect.max_attempts: must be >= 1 or None, got {self.max_attempts!r}")

    def delay(self, attempt: int, rng: random.Random | None = None) -> float:
        """The wait after failed attempt number `attempt` (0-based), jittered."""
        base = min(self.max_delay, self.initial * self.multiplier ** min(attempt, 64))
        u = (rng or random).uniform(-1.0, 1.0)
        return base * (1.0 + self.jitter * u)


@dataclasses.dataclass(frozen=True)
class Reconnected:
    """What one reconnect found."""

    session_kept: bool  # the server still knew the token (False: it restarted, a new session)
    old_session_id: int
    session_id: int
    attempts: int
    seconds: float  # from the failure to being back
    refused: str = ""  # the server's message refusing the old token (UNAUTHENTICATED), if it did
    # Why the old session is gone: "restarted" (another server instance answers: nothing of the
    # old server survives), "closed" (the same server closed it: idle for --session-idle-seconds,
    # or CloseSession), "" (kept, or a server that does not say its instance).
    cause: str = ""

    def __str__(self) -> str:
        tries = f"{self.attempts} attempt{'s' if self.attempts != 1 else ''}, {self.seconds:.2f} s"
        old, new = self.old_session_id, self.session_id
        if self.session_kept:
            return f"reconnected, session {new} kept ({tries})"
        if self.cause == "closed":
            return f"the server closed session {old} ({self.refused}); now session {new} ({tries})"
        if self.cause == "restarted":
            return f"the server restarted: session {old} is gone, now session {new} ({tries})"
        return f"session {old} is gone (the server restarted or closed it: {self.refused}); now session {new} ({tries})"


__all__ = ["Backoff", "Reconnected"]

"""The one exception of the client: a failed call, with the server's gRPC status and message."""

from __future__ import annotations

import grpc


class KinedynError(Exception):
    """A call the server (or the transport) refused.

    `code` is the grpc.StatusCode (INVALID_ARGUMENT names the field, NOT_FOUND an unknown id
    or name, ... see proto/kinedyn/v1/animation.proto), `message` the server's text and `rpc`
    the method that failed.
    """

    # The client's Reconnected when the error follows a reconnect (SessionResetError,
    # WorldGoneError): whether the server restarted or refused the session, and the new session.
    reconnect = None

    def __init__(self, code: grpc.StatusCode, message: str, rpc: str = ""):
        self.code = code
        self.message = message
        self.rpc = rpc
        where = f"{rpc}: " if rpc else ""
        super().__init__(f"{where}{code.name}: {message}")

    @classmethod
    def from_rpc_error(cls, err: grpc.RpcError, rpc: str = "") -> KinedynError:
        code = err.code() if hasattr(err, "code") else grpc.StatusCode.UNKNOWN
        details = err.details() if hasattr(err, "details") else str(err)
        return cls(code or grpc.StatusCode.UNKNOWN, details or "", rpc)

    @classmethod
    def from_code_number(cls, number: int, message: str, rpc: str = "") -> KinedynError:
        """From a numeric status (Play results carry the code as an int)."""
        for code in grpc.StatusCode:
            if code.value[0] == number:
                return cls(code, message, rpc)
        return cls(grpc.StatusCode.UNKNOWN, f"status {number}: {message}", rpc)


class ServerLostError(KinedynError):
    """The server went away and did not come back within the client's reconnect budget
    (code UNAVAILABLE; the message says how long and how often it was tried)."""


class SessionResetError(KinedynError):
    """A call failed because the server restarted under it (code UNAVAILABLE), or refused its
    session's token (code UNAUTHENTICATED: restarted, or closed the session as idle; the call was
    not applied).  The client has reconnected with a new session; the call was not retried, and
    the old session's worlds and characters are gone."""


class WorldGoneError(KinedynError):
    """A frame stream's world does not exist after a reconnect (code NOT_FOUND): the server
    restarted and worlds do not survive a restart."""

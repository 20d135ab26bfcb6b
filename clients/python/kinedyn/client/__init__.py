"""The thin client of the kinedyn animation server: grpcio, protobuf and numpy only.

from kinedyn.client import connect, KinedynError
c = connect("127.0.0.1:50051")
w = c.create_world("arena").world_id
me = c.spawn(w, (0, 0, 0)).character_id
print(c.request_action(me, "punch", "BLEND", "IMMEDIATE"))
c.apply_impulse(me, "chest", (0, 0, -30))
for frame in c.frames(w):        # Frame: poses (numpy), events, garments, diagnostics
    print(frame.tick, [str(e) for e in frame.events])
"""

from kinedyn.client.connection import (
    ActionDecision,
    ActionInfo,
    Client,
    Spawned,
    UploadedClip,
    WorldInfo,
    connect,
)
from kinedyn.client.errors import KinedynError, ServerLostError, SessionResetError, WorldGoneError
from kinedyn.client.frames import Diagnostics, Event, Frame, FrameStream, Garment, decode_frame
from kinedyn.client.play import PlaySession
from kinedyn.client.poses import Poses, decode_pose_block, dequantize_quaternions
from kinedyn.client.reconnect import Backoff, Reconnected

__all__ = [
    "ActionDecision",
    "ActionInfo",
    "Backoff",
    "Client",
    "Diagnostics",
    "Event",
    "Frame",
    "FrameStream",
    "Garment",
    "KinedynError",
    "PlaySession",
    "Poses",
    "Reconnected",
    "ServerLostError",
    "SessionResetError",
    "Spawned",
    "UploadedClip",
    "WorldGoneError",
    "WorldInfo",
    "connect",
    "decode_frame",
    "decode_pose_block",
    "dequantize_quaternions",
]

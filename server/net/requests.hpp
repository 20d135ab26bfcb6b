#pragma once
// The handlers of the Animation RPCs, independent of how they arrived (unary call or a Play
// command), so both paths answer the same way.  Each checks its arguments (INVALID_ARGUMENT
// naming the field), ids (NOT_FOUND), ownership (PERMISSION_DENIED) and limits
// (RESOURCE_EXHAUSTED) before anything changes, then queues its command for the next tick.
#include <grpcpp/support/status.h>

#include "kinedyn/v1/animation.grpc.pb.h"
#include "net/server_state.hpp"

namespace kinedyn::net {

/// `client`: who asks (client_address of the peer), for the per-client session cap.
grpc::Status open_session(ServerState&, const v1::OpenSessionRequest&, v1::OpenSessionResponse&,
                          const std::string& client = "local");
/// CloseSession: as below, its streams ending with UNAUTHENTICATED "session N closed:
/// CloseSession; ...".
grpc::Status close_session(ServerState&, const Session&, const v1::CloseSessionRequest&,
                           v1::CloseSessionResponse&);
/// Closes `session` (CloseSession, the idle reaper): its token unknown from now on, every stream
/// it opened in any world ended with `why`, its worlds closed, its characters elsewhere
/// despawned, its places under the session caps freed.
grpc::Status close_session(ServerState&, const Session&, const grpc::Status& why,
                           v1::CloseSessionResponse&);

grpc::Status create_world(ServerState&, const Session&, const v1::CreateWorldRequest&,
                          v1::CreateWorldResponse&);
grpc::Status list_worlds(ServerState&, const Session&, const v1::ListWorldsRequest&,
                         v1::ListWorldsResponse&);
grpc::Status close_world(ServerState&, const Session&, const v1::CloseWorldRequest&,
                         v1::CloseWorldResponse&);

grpc::Status spawn(ServerState&, const Session&, const v1::SpawnRequest&, v1::SpawnResponse&);
grpc::Status despawn(ServerState&, const Session&, const v1::DespawnRequest&, v1::DespawnResponse&);

grpc::Status list_actions(ServerState&, const Session&, const v1::ListActionsRequest&,
                          v1::ListActionsResponse&);
grpc::Status upload_clip(ServerState&, const Session&, const v1::UploadClipRequest&,
                         v1::UploadClipResponse&);
/// UploadClip's import of a checked request (also the replay's): the clip named and sourced as
/// an upload; INVALID_ARGUMENT naming the line and the reason when it does not import.
grpc::Status import_upload(const v1::UploadClipRequest& req, std::shared_ptr<const Clip>& clip);
grpc::Status request_action(ServerState&, const Session&, const v1::RequestActionRequest&,
                            v1::RequestActionResponse&);

grpc::Status apply_impulse(ServerState&, const Session&, const v1::ApplyImpulseRequest&,
                           v1::ApplyImpulseResponse&);
grpc::Status apply_force(ServerState&, const Session&, const v1::ApplyForceRequest&,
                         v1::ApplyForceResponse&);
grpc::Status attach_load(ServerState&, const Session&, const v1::AttachLoadRequest&,
                         v1::AttachLoadResponse&);
grpc::Status release_load(ServerState&, const Session&, const v1::ReleaseLoadRequest&,
                          v1::ReleaseLoadResponse&);

grpc::Status get_stats(ServerState&, const Session&, const v1::GetStatsRequest&,
                       v1::GetStatsResponse&);

/// For StreamFrames and Play: checks the world and the subscription (`field` names it in
/// errors) and returns the world's hub and the subscription kind.  Adding the stream to the hub
/// is the caller's (the hub enforces the subscriber limit).
grpc::Status join_world(ServerState&, const Session&, std::uint32_t world_id,
                        const v1::Subscription& subscription, const char* field,
                        SubscriptionKind& kind, std::shared_ptr<WorldHub>& hub);

// Shared lookups, with ServerState::mutex held.
grpc::Status find_world_locked(ServerState&, std::uint32_t world_id, WorldEntry*& out);
grpc::Status find_own_character_locked(ServerState&, const Session&, std::uint32_t character_id,
                                       CharacterEntry*& character, WorldEntry*& world);
/// Queues a command on a world, RESOURCE_EXHAUSTED when this tick's queue is full.
grpc::Status submit_locked(WorldEntry& world, world::Command command, world::Tick& tick);

}  // namespace kinedyn::net

#include "net/animation_service.hpp"

#include "net/client_address.hpp"
#include "net/frames_reactor.hpp"
#include "net/log.hpp"
#include "net/play_reactor.hpp"
#include "net/requests.hpp"
#include "net/status.hpp"

namespace kinedyn::net {

namespace {

void log_result(const char* rpc, std::uint64_t session, const grpc::Status& s) {
  if (s.ok()) {
    if (log_enabled(LogLevel::Debug))
      log(LogLevel::Debug, "request", {{"rpc", rpc}, {"session", session}});
    return;
  }
  log(s.error_code() == grpc::StatusCode::INTERNAL ? LogLevel::Error : LogLevel::Info,
      "request_failed",
      {{"rpc", rpc},
       {"session", session},
       {"code", status_code_name(s.error_code())},
       {"message", s.error_message()}});
}

}  // namespace

std::shared_ptr<Session> AnimationService::admit(Ctx* ctx, const char*, grpc::Status& status) {
  if (state_.shutting_down()) {
    status = unavailable("server shutting down");
    return nullptr;
  }
  auto session = state_.authenticate(*ctx, status);
  if (!session) return nullptr;
  if (!session->limiter.try_acquire()) {
    status = request_rate_exceeded(session->id, state_.options().max_requests_per_second,
                                   state_.options().max_request_burst);
    return nullptr;
  }
  return session;
}

template <class Req, class Resp>
grpc::ServerUnaryReactor* AnimationService::serve(
    Ctx* ctx, const char* rpc, const Req* req, Resp* resp,
    grpc::Status (*handler)(ServerState&, const Session&, const Req&, Resp&)) {
  grpc::Status status;
  std::shared_ptr<Session> session = admit(ctx, rpc, status);
  if (session) {
    try {
      status = handler(state_, *session, *req, *resp);
    } catch (const std::exception& e) {
      // A handler bug must not take the server down: the caller gets INTERNAL, the log the why.
      status = internal_error(std::string(rpc) + ": " + e.what());
    }
  }
  log_result(rpc, session ? session->id : 0, status);
  grpc::ServerUnaryReactor* r = ctx->DefaultReactor();
  r->Finish(status);
  return r;
}

grpc::ServerUnaryReactor* AnimationService::OpenSession(Ctx* ctx, const v1::OpenSessionRequest* req,
                                                        v1::OpenSessionResponse* resp) {
  grpc::Status status = state_.shutting_down()
                            ? unavailable("server shutting down")
                            : open_session(state_, *req, *resp, client_address(ctx->peer()));
  log_result("OpenSession", resp->session_id(), status);
  grpc::ServerUnaryReactor* r = ctx->DefaultReactor();
  r->Finish(status);
  return r;
}

#define KINEDYN_UNARY(Rpc, handler)                                                      \
  grpc::ServerUnaryReactor* AnimationService::Rpc(Ctx* ctx, const v1::Rpc##Request* req, \
                                                  v1::Rpc##Response* resp) {             \
    return serve(ctx, #Rpc, req, resp, &handler);                                        \
  }

KINEDYN_UNARY(CloseSession, close_session)
KINEDYN_UNARY(CreateWorld, create_world)
KINEDYN_UNARY(ListWorlds, list_worlds)
KINEDYN_UNARY(CloseWorld, close_world)
KINEDYN_UNARY(Spawn, spawn)
KINEDYN_UNARY(Despawn, despawn)
KINEDYN_UNARY(ListActions, list_actions)
KINEDYN_UNARY(UploadClip, upload_clip)
KINEDYN_UNARY(RequestAction, request_action)
KINEDYN_UNARY(ApplyImpulse, apply_impulse)
KINEDYN_UNARY(ApplyForce, apply_force)
KINEDYN_UNARY(AttachLoad, attach_load)
KINEDYN_UNARY(ReleaseLoad, release_load)
KINEDYN_UNARY(GetStats, get_stats)
#undef KINEDYN_UNARY

grpc::ServerWriteReactor<grpc::ByteBuffer>* AnimationService::StreamFrames(
    Ctx* ctx, const grpc::ByteBuffer* request) {
  grpc::Status status;
  std::shared_ptr<Session> session = admit(ctx, "StreamFrames", status);
  return FramesReactor::start(state_, ctx, request, std::move(session), status);
}

grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>* AnimationService::Play(Ctx* ctx) {
  grpc::Status status;
  std::shared_ptr<Session> session = admit(ctx, "Play", status);
  if (!status.ok()) log_result("Play", 0, status);
  return PlayReactor::start(state_, ctx, std::move(session), status);
}

}  // namespace kinedyn::net

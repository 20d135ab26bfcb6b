#include "net/play_reactor.hpp"

#include <grpcpp/impl/codegen/proto_utils.h>

#include "net/log.hpp"
#include "net/requests.hpp"
#include "net/status.hpp"

namespace kinedyn::net {

PlayReactor::PlayReactor(ServerState& state, std::shared_ptr<Session> session)
    : FrameStream(state.options().subscriber_queue_frames, true),
      state_(state),
      session_(std::move(session)) {}

grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>* PlayReactor::start(
    ServerState& state, grpc::CallbackServerContext*, std::shared_ptr<Session> session,
    const grpc::Status& admitted) {
  std::shared_ptr<PlayReactor> r(new PlayReactor(state, std::move(session)));
  r->self_ = r;
  if (!admitted.ok()) {
    r->end(admitted);
    return r.get();
  }
  r->read_next();
  return r.get();
}

void PlayReactor::read_next() { StartRead(&in_); }

grpc::Status PlayReactor::join(const v1::PlayJoin& j) {
  SubscriptionKind kind;
  std::shared_ptr<WorldHub> hub;
  grpc::Status s =
      join_world(state_, *session_, j.world_id(), j.subscription(), "join.subscription", kind, hub);
  if (!s.ok()) return s;
  set_kind(std::move(kind));
  set_owner(session_->id, session_->activity);
  // self_ is the owning pointer; the hub shares it.
  if (s = hub->add(self_); !s.ok()) return s;
  hub_ = std::move(hub);
  world_ = j.world_id();
  log(LogLevel::Info, "stream_opened",
      {{"rpc", "Play"}, {"session", session_->id}, {"world", world_}});
  return grpc::Status::OK;
}

namespace {

template <class Req, class Resp>
grpc::Status dispatch(ServerState& st, const Session& session, const Req& req, Resp* resp,
                      grpc::Status (*handler)(ServerState&, const Session&, const Req&, Resp&)) {
  try {
    return handler(st, session, req, *resp);
  } catch (const std::exception& e) {
    log(LogLevel::Error, "request_crashed", {{"rpc", "Play"}, {"what", e.what()}});
    return internal_error(e.what());
  }
}

}  // namespace

v1::PlayCommandResult PlayReactor::run(const v1::PlayCommand& cmd) {
  v1::PlayCommandResult out;
  out.set_request_id(cmd.request_id());
  grpc::Status s;
  session_->activity->touch();
  if (session_->activity->closed()) {
    // The stream outlived its session (CloseSession, or closed idle): it commands nothing.
    s = session_closed(session_->id);
  } else if (!session_->limiter.try_acquire()) {
    s = request_rate_exceeded(session_->id, state_.options().max_requests_per_second,
                              state_.options().max_request_burst);
  } else {
    switch (cmd.command_case()) {
      case v1::PlayCommand::kSpawn: {
        v1::SpawnRequest req = cmd.spawn();
        if (req.world_id() == 0) req.set_world_id(world_);
        if (req.world_id() != world_)
          s = invalid_argument("spawn.world_id: this stream joined world " +
                               std::to_string(world_));
        else
          s = dispatch(state_, *session_, req, out.mutable_spawn(), &spawn);
        break;
      }
      case v1::PlayCommand::kDespawn:
        s = dispatch(state_, *session_, cmd.despawn(), out.mutable_despawn(), &despawn);
        break;
      case v1::PlayCommand::kRequestAction:
        s = dispatch(state_, *session_, cmd.request_action(), out.mutable_request_action(),
                     &request_action);
        break;
      case v1::PlayCommand::kApplyImpulse:
        s = dispatch(state_, *session_, cmd.apply_impulse(), out.mutable_apply_impulse(),
                     &apply_impulse);
        break;
      case v1::PlayCommand::kApplyForce:
        s = dispatch(state_, *session_, cmd.apply_force(), out.mutable_apply_force(), &apply_force);
        break;
      case v1::PlayCommand::kAttachLoad:
        s = dispatch(state_, *session_, cmd.attach_load(), out.mutable_attach_load(), &attach_load);
        break;
      case v1::PlayCommand::kReleaseLoad:
        s = dispatch(state_, *session_, cmd.release_load(), out.mutable_release_load(),
                     &release_load);
        break;
      case v1::PlayCommand::COMMAND_NOT_SET:
        s = invalid_argument("command: not set");
        break;
    }
  }
  if (!s.ok()) {
    out.clear_result();
    log(LogLevel::Info, "request_failed",
        {{"rpc", "Play"},
         {"session", session_->id},
         {"request_id", cmd.request_id()},
         {"code", status_code_name(s.error_code())},
         {"message", s.error_message()}});
  }
  out.set_code(static_cast<int>(s.error_code()));
  out.set_message(s.error_message());
  return out;
}

void PlayReactor::OnReadDone(bool ok) {
  if (!ok) {
    // The client finished sending (or left).  A joined stream keeps its frames coming until the
    // client cancels; one that never joined has nothing to stream.
    {
      std::lock_guard<std::mutex> lock(read_mutex_);
      reads_over_ = true;
    }
    if (!hub_) end(grpc::Status::OK);
    return;
  }
  v1::PlayRequest req;
  grpc::ByteBuffer copy(in_);
  if (!grpc::SerializationTraits<v1::PlayRequest>::Deserialize(&copy, &req).ok()) {
    end(invalid_argument("PlayRequest: not a valid message"));
    return;
  }
  if (!hub_) {
    grpc::Status s = req.has_join() ? join(req.join())
                                    : invalid_argument("Play: the first message must be join");
    if (!s.ok()) {
      log(LogLevel::Info, "request_failed",
          {{"rpc", "Play"},
           {"session", session_->id},
           {"code", status_code_name(s.error_code())},
           {"message", s.error_message()}});
      end(s);
      return;
    }
    read_next();
    return;
  }
  if (req.has_join()) {
    end(failed_precondition("join: this stream already joined world " + std::to_string(world_)));
    return;
  }
  v1::PlayResponse resp;
  *resp.mutable_result() = run(req.command());
  const int waiting = offer_message(resp.SerializeAsString());
  if (waiting < 0) return;  // ending
  {
    std::lock_guard<std::mutex> lock(read_mutex_);
    if (waiting >= kMaxWaitingResults) {
      read_paused_ = true;
      return;
    }
  }
  read_next();
}

void PlayReactor::message_sent(int waiting) {
  {
    std::lock_guard<std::mutex> lock(read_mutex_);
    if (!read_paused_ || reads_over_ || waiting >= kMaxWaitingResults / 2) return;
    read_paused_ = false;
  }
  read_next();
}

void PlayReactor::OnDone() {
  done();
  if (hub_) {
    hub_->remove(this);
    log(LogLevel::Info, "stream_closed",
        {{"rpc", "Play"},
         {"session", session_->id},
         {"world", world_},
         {"frames_dropped", frames_dropped_total()}});
  }
  hub_.reset();
  auto keep = std::move(self_);
}

}  // namespace kinedyn::net

#include "net/frames_reactor.hpp"

#include <grpcpp/impl/codegen/proto_utils.h>

#include "net/log.hpp"
#include "net/requests.hpp"
#include "net/status.hpp"

namespace kinedyn::net {

grpc::ServerWriteReactor<grpc::ByteBuffer>* FramesReactor::start(ServerState& state,
                                                                 grpc::CallbackServerContext* ctx,
                                                                 const grpc::ByteBuffer* request,
                                                                 std::shared_ptr<Session> session,
                                                                 const grpc::Status& admitted) {
  std::shared_ptr<FramesReactor> r(new FramesReactor(state.options().subscriber_queue_frames));
  r->self_ = r;
  grpc::Status status = admitted;
  v1::StreamFramesRequest req;
  if (status.ok()) {
    grpc::ByteBuffer copy(*request);
    status = grpc::SerializationTraits<v1::StreamFramesRequest>::Deserialize(&copy, &req);
    if (!status.ok()) status = invalid_argument("StreamFramesRequest: not a valid message");
  }
  SubscriptionKind kind;
  if (status.ok())
    status = join_world(state, *session, req.world_id(), req.subscription(), "subscription", kind,
                        r->hub_);
  if (status.ok()) {
    r->set_kind(std::move(kind));
    r->set_owner(session->id, session->activity);
    status = r->hub_->add(r);
  }
  if (!status.ok()) {
    r->hub_.reset();
    log(LogLevel::Info, "request_failed",
        {{"rpc", "StreamFrames"},
         {"session", session ? session->id : 0},
         {"code", status_code_name(status.error_code())},
         {"message", status.error_message()}});
    r->end(status);
    return r.get();
  }
  r->session_ = session->id;
  r->world_ = req.world_id();
  log(LogLevel::Info, "stream_opened",
      {{"rpc", "StreamFrames"},
       {"session", session->id},
       {"world", req.world_id()},
       {"peer", ctx->peer()}});
  return r.get();
}

void FramesReactor::OnDone() {
  done();
  if (hub_) {
    hub_->remove(this);
    log(LogLevel::Info, "stream_closed",
        {{"rpc", "StreamFrames"},
         {"session", session_},
         {"world", world_},
         {"frames_dropped", frames_dropped_total()}});
  }
  hub_.reset();
  auto keep = std::move(self_);  // the last reference may go here (or with a tick's offer)
}

}  // namespace kinedyn::net

#pragma once
// The gRPC server around the Animation service: listening (plaintext or TLS), message-size
// limit, the standard health service ("" and "kinedyn.v1.Animation"), server reflection, and
// an orderly shutdown (finish the tick, end every stream with UNAVAILABLE, drain the RPCs).
#include <grpcpp/server.h>

#include <chrono>
#include <memory>
#include <string>

#include "net/animation_service.hpp"
#include "net/server_state.hpp"
#include "net/session_reaper.hpp"

namespace kinedyn::net {

class AnimationServer {
 public:
  explicit AnimationServer(ServerOptions options);
  ~AnimationServer();

  /// Binds, starts serving and starts the worlds' clock.  Returns the address it listens on
  /// (with the port chosen when the requested one was 0).  Throws kinedyn::Error when it cannot.
  std::string start();

  /// Stops: health turns NOT_SERVING, the tick in progress finishes, streams end with
  /// UNAVAILABLE, in-flight calls get `grace` to complete before they are cancelled.
  void shutdown(std::chrono::milliseconds grace);

  ServerState& state() { return state_; }

 private:
  ServerState state_;
  AnimationService service_;
  std::unique_ptr<grpc::Server> server_;
  SessionReaper reaper_{state_};
  bool stopped_ = false;
};

}  // namespace kinedyn::net

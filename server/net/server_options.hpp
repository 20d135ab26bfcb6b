#pragma once
// Everything the server is started with (kinedyn-server's command line, server/app).
#include <cstddef>
#include <string>

namespace kinedyn::net {

struct ServerOptions {
  std::string listen = "127.0.0.1:50051";  // loopback unless told otherwise
  double tick_hz = 30.0;
  int threads = 0;       // the world thread pool; 0: one per core
  std::string data_dir;  // models/, actions/, clips/

  // Limits (ServerLimits in session.proto).
  int max_characters_per_world = 1000;
  int max_characters_per_session = 1000;
  double max_requests_per_second = 2000.0;
  int max_request_burst = 4000;
  std::size_t max_message_bytes = 8u << 20;
  std::size_t max_clip_bytes = 4u << 20;
  int max_subscribers_per_world = 64;
  int max_worlds = 256;
  int max_sessions = 4096;
  int max_sessions_per_client = 256;  // open at once from one client address
  // A session with no request (and no frame delivered to one of its streams) for this long is
  // closed (session_reaper.hpp); 0: never.
  double session_idle_seconds = 600.0;
  int subscriber_queue_frames = 8;  // frames a subscriber may fall behind before losing some

  std::string auth_secret;                // empty: no secret needed to open a session
  std::string tls_cert_pem, tls_key_pem;  // both empty: plaintext

  std::string record_path;  // --record FILE: the command log (command_recorder.hpp); empty: none
};

}  // namespace kinedyn::net

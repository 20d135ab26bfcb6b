#include "net/animation_server.hpp"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <grpcpp/security/server_credentials.h>
#include <grpcpp/server_builder.h>

#include "core/common/error.hpp"
#include "net/log.hpp"
#include "net/status.hpp"

namespace kinedyn::net {

namespace {

constexpr const char* kServiceName = "kinedyn.v1.Animation";

std::shared_ptr<grpc::ServerCredentials> credentials(const ServerOptions& o) {
  if (o.tls_cert_pem.empty()) return grpc::InsecureServerCredentials();
  grpc::SslServerCredentialsOptions ssl;
  ssl.pem_key_cert_pairs.push_back({o.tls_key_pem, o.tls_cert_pem});
  return grpc::SslServerCredentials(ssl);
}

// "host:0" with the chosen port.
std::string with_port(const std::string& listen, int port) {
  const auto colon = listen.rfind(':');
  return (colon == std::string::npos ? listen : listen.substr(0, colon)) + ":" +
         std::to_string(port);
}

}  // namespace

AnimationServer::AnimationServer(ServerOptions options)
    : state_(std::move(options)), service_(state_) {}

AnimationServer::~AnimationServer() { shutdown(std::chrono::milliseconds(0)); }

std::string AnimationServer::start() {
  const ServerOptions& o = state_.options();
  state_.open_recorder();
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(o.listen, credentials(o), &port);
  builder.RegisterService(&service_);
  builder.SetMaxReceiveMessageSize(static_cast<int>(o.max_message_bytes));
  // Notice peers that vanished without closing (a killed client behind a NAT).
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS, 20000);
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, 10000);
  // Accept the clients' keepalive pings (the Python client pings an open stream every 10 s, to
  // notice a network that went silent): gRPC's default allows one per 5 minutes while the
  // server sends nothing (a subscriber's window full), and answers a third with GOAWAY
  // "too_many_pings", dropping every stream of that connection.
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS, 5000);
  server_ = builder.BuildAndStart();
  if (!server_ || port == 0) {
    server_.reset();
    throw Error("cannot listen on " + o.listen);
  }
  if (auto* health = server_->GetHealthCheckService()) {
    health->SetServingStatus(true);
    health->SetServingStatus(kServiceName, true);
  }
  state_.start();
  reaper_.start();
  const std::string address = with_port(o.listen, port);
  log(LogLevel::Info, "server_started",
      {{"listen", address},
       {"tick_hz", o.tick_hz},
       {"threads", state_.pool.size()},
       {"tls", o.tls_cert_pem.empty() ? "off" : "on"},
       {"auth_secret", o.auth_secret.empty() ? "off" : "on"},
       {"data_dir", o.data_dir}});
  return address;
}

void AnimationServer::shutdown(std::chrono::milliseconds grace) {
  if (stopped_ || !server_) return;
  stopped_ = true;
  reaper_.stop();
  if (auto* health = server_->GetHealthCheckService()) {
    health->SetServingStatus(false);
    health->SetServingStatus(kServiceName, false);
  }
  const int streams = state_.shut_down(unavailable("server shutting down"));
  log(LogLevel::Info, "shutdown_started", {{"streams_ended", streams}});
  server_->Shutdown(std::chrono::system_clock::now() + grace);
  server_->Wait();
  log(LogLevel::Info, "shutdown_complete", {});
}

}  // namespace kinedyn::net

// kinedyn-server: the animation server (issue 7).  Listens on loopback by default, prints
// "listening on HOST:PORT" as the first line of stdout, logs one line per event on stderr, and
// on SIGTERM or SIGINT finishes the tick in progress, ends every stream with a status and
// exits 0.
#include <pthread.h>

#include <csignal>
#include <cstdio>
#include <iostream>

#include "app/allocator_policy.hpp"
#include "app/command_line.hpp"
#include "core/common/data_dir.hpp"
#include "core/common/error.hpp"
#include "core/model/model.hpp"
#include "net/animation_server.hpp"
#include "net/log.hpp"

using namespace kinedyn;

int main(int argc, char** argv) {
  // Block the stop signals in every thread (gRPC's and the world's inherit this mask); the main
  // thread waits for them with sigwait, so shutdown runs in ordinary code, not a handler.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  app::CommandLine cl;
  try {
    cl = app::parse_command_line(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const Error& e) {
    std::fprintf(stderr, "kinedyn-server: error: %s\n", e.what());
    return 2;
  }
  if (cl.help) {
    std::fputs(app::usage(), stdout);
    return 0;
  }
  app::configure_allocator(cl.allocator);  // before any thread starts
  if (cl.options.data_dir.empty()) cl.options.data_dir = data_dir();
  net::set_log_level(cl.log_level);
  app::AllocatorTrimmer trimmer(cl.allocator);  // off the tick thread, until exit

  net::AnimationServer server(cl.options);
  try {
    const std::string address = server.start();
    std::cout << "listening on " << address << std::endl;
  } catch (const Error& e) {
    net::log(net::LogLevel::Error, "start_failed", {{"reason", e.what()}});
    std::fprintf(stderr, "kinedyn-server: error: %s\n", e.what());
    return 1;
  }

  int signal = 0;
  sigwait(&stop_signals, &signal);
  net::log(net::LogLevel::Info, "signal", {{"signal", signal == SIGTERM ? "SIGTERM" : "SIGINT"}});
  server.shutdown(std::chrono::milliseconds(2000));
  return 0;
}

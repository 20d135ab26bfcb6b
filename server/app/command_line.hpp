#pragma once
// kinedyn-server's command line → ServerOptions.  Strict: an unknown flag, a missing value or a
// value out of range is an error naming the flag (exit status 2), never a silent default.
#include <string>
#include <vector>

#include "app/allocator_policy.hpp"
#include "net/log.hpp"
#include "net/server_options.hpp"

namespace kinedyn::app {

struct CommandLine {
  net::ServerOptions options;
  net::LogLevel log_level = net::LogLevel::Info;
  AllocatorOptions allocator;
  bool help = false;
};

/// Throws kinedyn::Error ("--flag: reason").  Reads the files the flags name (secret, TLS).
CommandLine parse_command_line(const std::vector<std::string>& args);

const char* usage();

}  // namespace kinedyn::app

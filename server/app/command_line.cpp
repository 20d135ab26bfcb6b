#include "app/command_line.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/common/error.hpp"

namespace kinedyn::app {

namespace {

double number(const std::string& flag, const std::string& v, double lo, double hi) {
  std::size_t used = 0;
  double x = 0.0;
  try {
    x = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size() || v.empty() || !std::isfinite(x))
    throw Error(flag + ": '" + v + "' is not a number");
  if (x < lo || x > hi) {
    std::ostringstream m;
    m << flag << ": " << v << " is outside [" << lo << ", " << hi << "]";
    throw Error(m.str());
  }
  return x;
}

long integer(const std::string& flag, const std::string& v, long lo, long hi) {
  const double x = number(flag, v, static_cast<double>(lo), static_cast<double>(hi));
  if (x != std::floor(x)) throw Error(flag + ": '" + v + "' is not a whole number");
  return static_cast<long>(x);
}

std::string read_file(const std::string& flag, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(flag + ": cannot read " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

const char* usage() {
  return "usage: kinedyn-server [--listen HOST:PORT] [--tick-hz HZ] [--threads N]\n"
         "                      [--max-characters N] [--auth-secret-file F]\n"
         "                      [--tls-cert F --tls-key F] [options]\n"
         "\n"
         "  --listen HOST:PORT          where to listen (default 127.0.0.1:50051; port 0: any "
         "free\n"
         "                              port; the first line of stdout is 'listening on "
         "HOST:PORT')\n"
         "  --tick-hz HZ                world tick rate (default 30)\n"
         "  --threads N                 threads stepping characters (default: one per core)\n"
         "  --max-characters N          characters per world (default 1000)\n"
         "  --max-session-characters N  characters per session (default 1000)\n"
         "  --max-request-rate R        requests per second per session (default 2000)\n"
         "  --max-request-burst N       requests at once per session (default 4000)\n"
         "  --max-message-bytes N       largest request (default 8388608)\n"
         "  --max-clip-bytes N          largest UploadClip BVH (default 4194304)\n"
         "  --max-subscribers N         streams per world (default 64)\n"
         "  --max-worlds N              worlds (default 256)\n"
         "  --max-sessions N            open sessions (default 4096)\n"
         "  --max-sessions-per-client N open sessions from one client address (default 256)\n"
         "  --session-idle-seconds S    close a session after S s without a request or a frame\n"
         "                              read from its streams (default 600; 0: never)\n"
         "  --subscriber-queue N        frames a stream may fall behind before it loses frames\n"
         "                              (default 8)\n"
         "  --auth-secret-file F        OpenSession must present this file's contents (trailing\n"
         "                              newline ignored)\n"
         "  --tls-cert F --tls-key F    serve TLS with this PEM certificate chain and key\n"
         "  --data-dir DIR              models/, actions/, clips/ (default: the repository's "
         "data/)\n"
         "  --log-level LEVEL           debug, info, warn or error (default info)\n"
         "  --malloc-arenas N           glibc malloc arenas (default 2; 0: glibc's own limit)\n"
         "  --malloc-trim-seconds S     return free heap pages to the kernel every S s and\n"
         "                              after every despawn (malloc_trim; default 10; 0: never)\n"
         "  --record FILE               write every command the worlds apply, with its tick, to\n"
         "                              FILE (`kinedyn replay FILE --out DIR` re-runs it)\n";
}

CommandLine parse_command_line(const std::vector<std::string>& args) {
  CommandLine cl;
  net::ServerOptions& o = cl.options;
  std::string secret_file, cert_file, key_file;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& flag = args[i];
    if (flag == "--help" || flag == "-h") {
      cl.help = true;
      continue;
    }
    if (flag.rfind("--", 0) != 0) throw Error("unexpected argument '" + flag + "'");
    if (i + 1 >= args.size()) throw Error(flag + ": needs a value");
    const std::string& v = args[++i];
    if (flag == "--listen") {
      if (v.empty() || v.find(':') == std::string::npos) throw Error(flag + ": expected HOST:PORT");
      o.listen = v;
    } else if (flag == "--tick-hz") {
      o.tick_hz = number(flag, v, 1.0, 1000.0);
    } else if (flag == "--threads") {
      o.threads = static_cast<int>(integer(flag, v, 1, 256));
    } else if (flag == "--max-characters") {
      o.max_characters_per_world = static_cast<int>(integer(flag, v, 1, 100000));
    } else if (flag == "--max-session-characters") {
      o.max_characters_per_session = static_cast<int>(integer(flag, v, 1, 100000));
    } else if (flag == "--max-request-rate") {
      o.max_requests_per_second = number(flag, v, 0.1, 1e7);
    } else if (flag == "--max-request-burst") {
      o.max_request_burst = static_cast<int>(integer(flag, v, 1, 10000000));
    } else if (flag == "--max-message-bytes") {
      o.max_message_bytes = static_cast<std::size_t>(integer(flag, v, 1024, 1l << 30));
    } else if (flag == "--max-clip-bytes") {
      o.max_clip_bytes = static_cast<std::size_t>(integer(flag, v, 1, 1l << 30));
    } else if (flag == "--max-subscribers") {
      o.max_subscribers_per_world = static_cast<int>(integer(flag, v, 1, 100000));
    } else if (flag == "--max-worlds") {
      o.max_worlds = static_cast<int>(integer(flag, v, 1, 100000));
    } else if (flag == "--max-sessions") {
      o.max_sessions = static_cast<int>(integer(flag, v, 1, 10000000));
    } else if (flag == "--max-sessions-per-client") {
      o.max_sessions_per_client = static_cast<int>(integer(flag, v, 1, 10000000));
    } else if (flag == "--malloc-arenas") {
      cl.allocator.arenas = static_cast<int>(integer(flag, v, 0, 1024));
    } else if (flag == "--malloc-trim-seconds") {
      cl.allocator.trim_seconds = number(flag, v, 0.0, 86400.0);
    } else if (flag == "--session-idle-seconds") {
      o.session_idle_seconds = number(flag, v, 0.0, 1e9);
    } else if (flag == "--subscriber-queue") {
      o.subscriber_queue_frames = static_cast<int>(integer(flag, v, 1, 1024));
    } else if (flag == "--auth-secret-file") {
      secret_file = v;
    } else if (flag == "--tls-cert") {
      cert_file = v;
    } else if (flag == "--tls-key") {
      key_file = v;
    } else if (flag == "--record") {
      if (v.empty()) throw Error(flag + ": needs a file name");
      o.record_path = v;
    } else if (flag == "--data-dir") {
      o.data_dir = v;
    } else if (flag == "--log-level") {
      if (!net::parse_log_level(v, cl.log_level))
        throw Error(flag + ": '" + v + "' is not one of debug, info, warn, error");
    } else {
      throw Error("unknown flag " + flag + " (see --help)");
    }
  }
  if (!secret_file.empty()) {
    o.auth_secret = read_file("--auth-secret-file", secret_file);
    while (!o.auth_secret.empty() && (o.auth_secret.back() == '\n' || o.auth_secret.back() == '\r'))
      o.auth_secret.pop_back();
    if (o.auth_secret.empty()) throw Error("--auth-secret-file: " + secret_file + " is empty");
  }
  if (cert_file.empty() != key_file.empty())
    throw Error("--tls-cert and --tls-key: give both or neither");
  if (!cert_file.empty()) {
    o.tls_cert_pem = read_file("--tls-cert", cert_file);
    o.tls_key_pem = read_file("--tls-key", key_file);
  }
  if (o.max_request_burst < 1) throw Error("--max-request-burst: must be >= 1");
  return cl;
}

}  // namespace kinedyn::app

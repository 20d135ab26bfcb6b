// kinedyn-replay LOG --out DIR: re-runs a command log of kinedyn-server --record without the
// network and writes every world's frames (net/replay.hpp).  `kinedyn replay` runs this.
// Prints a JSON summary (also OUT/replay.json); a bad log or argument: one line on stderr, exit 2.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "net/replay.hpp"

using namespace kinedyn;

namespace {

const char* kUsage =
    "usage: kinedyn-replay LOG --out DIR [--threads N] [--data-dir DIR]\n"
    "                      [--encoding full|quantized|none] [--cloth none|coarse|tessellated]\n"
    "                      [--diagnostics] [--partial]\n"
    "  writes DIR/world-<id>.frames (uint32 LE length + kinedyn.v1.Frame, one per tick from 1)\n"
    "  and DIR/replay.json; defaults: --threads 1, --encoding full, --cloth tessellated, the\n"
    "  log's data directory; --partial replays a log whose server did not stop cleanly\n";

net::ReplayOptions parse(const std::vector<std::string>& args) {
  net::ReplayOptions o;
  o.kind.encoding = kinedyn::v1::POSE_ENCODING_FULL;
  o.kind.cloth = kinedyn::v1::CLOTH_DETAIL_TESSELLATED;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw Error(a + ": needs a value");
      return args[++i];
    };
    if (a == "--out") {
      o.out_dir = value();
    } else if (a == "--threads") {
      const std::string& v = value();
      std::size_t used = 0;
      int n = 0;
      try {
        n = std::stoi(v, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != v.size() || n < 1 || n > 256) throw Error("--threads: '" + v + "' is not 1..256");
      o.threads = n;
    } else if (a == "--data-dir") {
      o.data_dir = value();
    } else if (a == "--encoding") {
      const std::string& v = value();
      if (v == "full")
        o.kind.encoding = kinedyn::v1::POSE_ENCODING_FULL;
      else if (v == "quantized")
        o.kind.encoding = kinedyn::v1::POSE_ENCODING_QUANTIZED;
      else if (v == "none")
        o.kind.encoding = kinedyn::v1::POSE_ENCODING_NONE;
      else
        throw Error("--encoding: '" + v + "' is not full, quantized or none");
    } else if (a == "--cloth") {
      const std::string& v = value();
      if (v == "none")
        o.kind.cloth = kinedyn::v1::CLOTH_DETAIL_NONE;
      else if (v == "coarse")
        o.kind.cloth = kinedyn::v1::CLOTH_DETAIL_COARSE;
      else if (v == "tessellated")
        o.kind.cloth = kinedyn::v1::CLOTH_DETAIL_TESSELLATED;
      else
        throw Error("--cloth: '" + v + "' is not none, coarse or tessellated");
    } else if (a == "--diagnostics") {
      o.kind.diagnostics = true;
    } else if (a == "--partial") {
      o.allow_unfinished = true;
    } else if (a.rfind("--", 0) == 0) {
      throw Error("unknown flag " + a + " (see --help)");
    } else if (o.log_path.empty()) {
      o.log_path = a;
    } else {
      throw Error("unexpected argument '" + a + "'");
    }
  }
  if (o.log_path.empty()) throw Error("no LOG given");
  if (o.out_dir.empty()) throw Error("--out DIR is required");
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  for (const auto& a : args)
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    }
  try {
    const net::ReplayOptions o = parse(args);
    const net::ReplaySummary s = net::replay_log(o);
    nlohmann::json j;
    j["log"] = o.log_path;
    j["records"] = s.records;
    j["ended_cleanly"] = s.ended_cleanly;
    j["threads"] = o.threads;
    j["data_dir"] = s.data_dir;
    j["worlds"] = nlohmann::json::array();
    for (const auto& w : s.worlds)
      j["worlds"].push_back({{"world_id", w.id},
                             {"name", w.name},
                             {"last_tick", w.last_tick},
                             {"frames", w.last_tick},
                             {"commands", w.commands},
                             {"closed", w.closed},
                             {"frame_bytes", w.frame_bytes},
                             {"file", w.file}});
    const std::string text = j.dump(1);
    std::ofstream(o.out_dir + "/replay.json") << text << "\n";
    std::cout << text << std::endl;
  } catch (const Error& e) {
    std::fprintf(stderr, "kinedyn-replay: error: %s\n", e.what());
    return 2;
  }
  return 0;
}

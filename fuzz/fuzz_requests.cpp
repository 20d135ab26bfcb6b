// The request layer without the network: each record of the input (request_ops.hpp) is decoded
// as its RPC's request message and handed to the handler the gRPC service calls
// (server/net/requests.hpp) — validation, ownership, limits, then the command queued for the
// next tick; Tick records run the worlds, so queued commands are applied too.
//
// Beyond "no crash, no sanitizer report", every input must leave the books straight: no handler
// answers INTERNAL or throws, every character a tick produces is finite, each session's count of
// characters matches the characters it owns, and closing every session leaves no world, no
// character and no session behind.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "core/common/data_dir.hpp"
#include "core/world/character.hpp"
#include "fuzz_input.hpp"
#include "net/log.hpp"
#include "net/requests.hpp"
#include "net/session_reaper.hpp"
#include "request_ops.hpp"

namespace {

using namespace kinedyn;
using namespace kinedyn::net;
using google::protobuf::FieldDescriptor;
using google::protobuf::Message;

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "fuzz_requests: %s\n", what.c_str());
  std::abort();
}

ServerState& state() {
  static ServerState* st = [] {
    set_log_level(LogLevel::Error);
    ServerOptions o;
    o.data_dir = data_dir();
    o.threads = 1;
    o.max_characters_per_world = 6;
    o.max_characters_per_session = 4;
    o.max_worlds = 3;
    o.max_sessions = 8;
    o.max_clip_bytes = 64 << 10;
    o.max_subscribers_per_world = 2;
    return new ServerState(o);  // kept for the process: the catalog, models and pool load once
  }();
  return *st;
}

struct Run {
  ServerState& st = state();
  std::vector<std::shared_ptr<Session>> sessions;
  std::size_t current = 0;
  std::vector<std::uint32_t> worlds, characters;  // made by this input, in creation order
  int ticks = 0;

  const Session& session() { return *sessions[current % sessions.size()]; }

  static std::uint32_t local(std::uint32_t v, const std::vector<std::uint32_t>& made) {
    return (v >= 1 && v <= made.size()) ? made[v - 1] : v;
  }

  // Ids 1..N → the N worlds (characters) this input made; any other value is left as sent.
  void remap_ids(Message& m) {
    const auto* d = m.GetDescriptor();
    const auto* r = m.GetReflection();
    for (int i = 0; i < d->field_count(); ++i) {
      const FieldDescriptor* f = d->field(i);
      if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
        if (f->is_repeated()) {
          for (int k = 0; k < r->FieldSize(m, f); ++k)
            remap_ids(*r->MutableRepeatedMessage(&m, f, k));
        } else if (r->HasField(m, f)) {
          remap_ids(*r->MutableMessage(&m, f));
        }
        continue;
      }
      if (f->cpp_type() != FieldDescriptor::CPPTYPE_UINT32) continue;
      const bool world = f->name() == "world_id";
      const bool character = f->name() == "character_id" || f->name() == "character_ids";
      if (!world && !character) continue;
      const auto& made = world ? worlds : characters;
      if (f->is_repeated()) {
        for (int k = 0; k < r->FieldSize(m, f); ++k)
          r->SetRepeatedUInt32(&m, f, k, local(r->GetRepeatedUInt32(m, f, k), made));
      } else {
        r->SetUInt32(&m, f, local(r->GetUInt32(m, f), made));
      }
    }
  }

  void check(const char* rpc, const grpc::Status& s) {
    if (s.error_code() == grpc::StatusCode::INTERNAL)
      fail(std::string(rpc) + " answered INTERNAL: " + s.error_message());
    if (!s.ok() && s.error_message().empty()) fail(std::string(rpc) + " failed without a message");
  }

  template <class Req, class Resp>
  bool call(const char* rpc, const std::string& bytes,
            grpc::Status (*handler)(ServerState&, const Session&, const Req&, Resp&), Resp& resp) {
    Req req;
    if (!req.ParseFromString(bytes)) return false;  // gRPC rejects it before any handler
    remap_ids(req);
    const grpc::Status s = handler(st, session(), req, resp);
    check(rpc, s);
    return s.ok();
  }

  template <class Req, class Resp>
  bool call(const char* rpc, const std::string& bytes,
            grpc::Status (*handler)(ServerState&, const Session&, const Req&, Resp&)) {
    Resp resp;
    return call(rpc, bytes, handler, resp);
  }

  void open(const std::string& bytes) {
    v1::OpenSessionRequest req;
    if (!req.ParseFromString(bytes)) return;
    open(req);
  }

  void open(const v1::OpenSessionRequest& req) {
    v1::OpenSessionResponse resp;
    const grpc::Status s = open_session(st, req, resp);
    check("OpenSession", s);
    if (!s.ok()) return;
    std::lock_guard<std::mutex> lock(st.mutex);
    sessions.push_back(st.sessions.at(resp.token()));
    current = sessions.size() - 1;
  }

  void close_current() {
    const std::size_t i = current % sessions.size();
    v1::CloseSessionResponse resp;
    check("CloseSession", close_session(st, *sessions[i], v1::CloseSessionRequest{}, resp));
    sessions.erase(sessions.begin() + static_cast<long>(i));
  }

  void play(const std::string& bytes) {
    v1::PlayRequest req;
    if (!req.ParseFromString(bytes)) return;
    remap_ids(req);
    if (req.has_join()) {
      SubscriptionKind kind;
      std::shared_ptr<WorldHub> hub;
      check("Play.join", join_world(st, session(), req.join().world_id(), req.join().subscription(),
                                    "join.subscription", kind, hub));
      return;
    }
    // As PlayReactor::run: the same handlers; a spawn without a world goes to the first one.
    const v1::PlayCommand& c = req.command();
    v1::PlayCommandResult out;
    switch (c.command_case()) {
      case v1::PlayCommand::kSpawn: {
        v1::SpawnRequest s = c.spawn();
        if (s.world_id() == 0 && !worlds.empty()) s.set_world_id(worlds.front());
        spawned(spawn(st, session(), s, *out.mutable_spawn()), out.spawn().character_id());
        break;
      }
      case v1::PlayCommand::kDespawn:
        check("Play.despawn", despawn(st, session(), c.despawn(), *out.mutable_despawn()));
        break;
      case v1::PlayCommand::kRequestAction:
        check("Play.request_action",
              request_action(st, session(), c.request_action(), *out.mutable_request_action()));
        break;
      case v1::PlayCommand::kApplyImpulse:
        check("Play.apply_impulse",
              apply_impulse(st, session(), c.apply_impulse(), *out.mutable_apply_impulse()));
        break;
      case v1::PlayCommand::kApplyForce:
        check("Play.apply_force",
              apply_force(st, session(), c.apply_force(), *out.mutable_apply_force()));
        break;
      case v1::PlayCommand::kAttachLoad:
        check("Play.attach_load",
              attach_load(st, session(), c.attach_load(), *out.mutable_attach_load()));
        break;
      case v1::PlayCommand::kReleaseLoad:
        check("Play.release_load",
              release_load(st, session(), c.release_load(), *out.mutable_release_load()));
        break;
      case v1::PlayCommand::COMMAND_NOT_SET:
        break;
    }
  }

  void spawned(const grpc::Status& s, std::uint32_t id) {
    check("Spawn", s);
    if (s.ok()) characters.push_back(id);
  }

  void tick() {
    if (++ticks > 8) return;  // a few ticks say whether commands apply; more only cost time
    std::vector<WorldEntry> entries;
    {
      std::lock_guard<std::mutex> lock(st.mutex);
      for (auto& [id, w] : st.worlds) entries.push_back(w);
    }
    for (WorldEntry& w : entries) {
      w.world->tick(w.hub.get());
      for (const auto& c : w.world->characters()) {
        for (int k = 0; k < 3; ++k)
          fuzz::require_finite(c->state.root_position[k], "root position");
        for (int k = 0; k < 4; ++k)
          fuzz::require_finite(c->state.root_orientation[k], "root orientation");
        for (Eigen::Index j = 0; j < c->state.q.size(); ++j)
          fuzz::require_finite(c->state.q[j], "joint angle");
      }
    }
  }

  void run(const std::uint8_t* data, std::size_t size) {
    v1::OpenSessionRequest named;
    named.set_client_name("fuzz");
    open(named);
    open(named);
    std::size_t at = 0;
    for (int records = 0; at < size && records < 64; ++records) {
      const auto op =
          static_cast<fuzz::RequestOp>(data[at] % static_cast<int>(fuzz::RequestOp::Count));
      std::size_t len = 0;
      if (at + 3 <= size) len = data[at + 1] | (std::size_t{data[at + 2]} << 8);
      at = std::min(size, at + 3);
      len = std::min(len, size - at);
      const std::string bytes(reinterpret_cast<const char*>(data + at), len);
      at += len;
      if (sessions.empty()) open(named);
      if (sessions.empty()) fail("cannot open a session");
      dispatch(op, bytes);
    }
    check_books();
    while (!sessions.empty()) {
      current = 0;
      close_current();
    }
    std::lock_guard<std::mutex> lock(st.mutex);
    if (!st.worlds.empty() || !st.characters.empty() || !st.sessions.empty() ||
        !st.sessions_by_id.empty())
      fail("closing every session left " + std::to_string(st.worlds.size()) + " worlds, " +
           std::to_string(st.characters.size()) + " characters, " +
           std::to_string(st.sessions.size()) + " sessions");
  }

  void dispatch(fuzz::RequestOp op, const std::string& bytes) {
    using Op = fuzz::RequestOp;
    switch (op) {
      case Op::OpenSession:
        open(bytes);
        break;
      case Op::CloseSession:
        close_current();
        break;
      case Op::CreateWorld: {
        v1::CreateWorldResponse resp;
        if (call("CreateWorld", bytes, &create_world, resp))
          worlds.push_back(resp.world().world_id());
        break;
      }
      case Op::ListWorlds:
        call("ListWorlds", bytes, &list_worlds);
        break;
      case Op::CloseWorld:
        call("CloseWorld", bytes, &close_world);
        break;
      case Op::Spawn: {
        v1::SpawnResponse resp;
        if (call("Spawn", bytes, &spawn, resp)) characters.push_back(resp.character_id());
        break;
      }
      case Op::Despawn:
        call("Despawn", bytes, &despawn);
        break;
      case Op::ListActions:
        call("ListActions", bytes, &list_actions);
        break;
      case Op::UploadClip:
        call("UploadClip", bytes, &upload_clip);
        break;
      case Op::RequestAction:
        call("RequestAction", bytes, &request_action);
        break;
      case Op::ApplyImpulse:
        call("ApplyImpulse", bytes, &apply_impulse);
        break;
      case Op::ApplyForce:
        call("ApplyForce", bytes, &apply_force);
        break;
      case Op::AttachLoad:
        call("AttachLoad", bytes, &attach_load);
        break;
      case Op::ReleaseLoad:
        call("ReleaseLoad", bytes, &release_load);
        break;
      case Op::GetStats:
        call("GetStats", bytes, &get_stats);
        break;
      case Op::StreamFrames: {
        v1::StreamFramesRequest req;
        if (!req.ParseFromString(bytes)) break;
        remap_ids(req);
        SubscriptionKind kind;
        std::shared_ptr<WorldHub> hub;
        check("StreamFrames", join_world(st, session(), req.world_id(), req.subscription(),
                                         "subscription", kind, hub));
        break;
      }
      case Op::Play:
        play(bytes);
        break;
      case Op::Tick:
        tick();
        break;
      case Op::UseSession:
        current = bytes.empty() ? current + 1 : static_cast<unsigned char>(bytes[0]);
        break;
      case Op::Reap:
        // As the idle reaper closes them (an hour from now, everything is idle).  The sessions
        // stay in `sessions`: what a closed session's requests do is part of the test.
        reap_idle_sessions(st, 1.0, SessionActivity::now_ms() + 3600 * 1000);
        break;
      case Op::Count:
        break;
    }
  }

  // Each session's count of characters is the number it owns; each world's, the number in it.
  void check_books() {
    std::lock_guard<std::mutex> lock(st.mutex);
    for (const auto& [id, s] : st.sessions_by_id) {
      int owned = 0;
      for (const auto& [cid, c] : st.characters) owned += c.owner == id;
      if (owned != s->characters)
        fail("session " + std::to_string(id) + " counts " + std::to_string(s->characters) +
             " characters, owns " + std::to_string(owned));
    }
    for (const auto& [wid, w] : st.worlds) {
      int in = 0;
      for (const auto& [cid, c] : st.characters) in += c.world == wid;
      if (in != w.characters)
        fail("world " + std::to_string(wid) + " counts " + std::to_string(w.characters) +
             " characters, holds " + std::to_string(in));
    }
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Run run;
  run.run(data, size);
  return 0;
}

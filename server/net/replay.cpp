#include "net/replay.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <unordered_map>

#include "core/common/error.hpp"
#include "core/world/action_catalog.hpp"
#include "core/world/action_libraries.hpp"
#include "core/world/character_factory.hpp"
#include "core/world/character_synth.hpp"
#include "core/world/command_checks.hpp"
#include "core/world/model_library.hpp"
#include "core/world/world.hpp"
#include "net/command_log.hpp"
#include "net/frame_encoder.hpp"
#include "net/requests.hpp"
#include "net/wire.hpp"

namespace kinedyn::net {

namespace {

// Writes every frame of one world, as a subscriber of the replay's kind receives it.
class FrameFile : public world::FrameListener {
 public:
  FrameFile(const std::string& path, const SubscriptionKind& kind) : path_(path), encoder_(kind) {
    file_ = std::fopen(path.c_str(), "wb");
    if (!file_) throw Error(path + ": cannot create: " + std::strerror(errno));
  }
  ~FrameFile() override { close(); }

  void on_frame(const world::World& w) override {
    encoder_.encode(w, bytes_);
    unsigned char len[4];
    const auto n = static_cast<std::uint32_t>(bytes_.size());
    for (int i = 0; i < 4; ++i) len[i] = static_cast<unsigned char>((n >> (8 * i)) & 0xffu);
    if (std::fwrite(len, 1, 4, file_) != 4 ||
        std::fwrite(bytes_.data(), 1, bytes_.size(), file_) != bytes_.size())
      throw Error(path_ + ": cannot write");
    written_ += 4 + bytes_.size();
  }
  void close() {
    if (file_ && std::fclose(file_) != 0) {
      file_ = nullptr;
      throw Error(path_ + ": cannot write");
    }
    file_ = nullptr;
  }
  std::uint64_t written() const { return written_; }

 private:
  std::string path_;
  FrameEncoder encoder_;
  std::FILE* file_ = nullptr;
  std::string bytes_;
  std::uint64_t written_ = 0;
};

// The server's shared state without sessions and network (server_state.hpp).
struct Libraries {
  explicit Libraries(const std::string& dir)
      : models(dir), actions(dir), factory(dir), action_libraries(dir) {}
  world::ModelLibrary models;
  world::ActionCatalog actions;
  world::CharacterFactory factory;
  world::ActionLibraries action_libraries;
};

struct Run {
  std::shared_ptr<world::World> world;
  std::unique_ptr<FrameFile> frames;
  ReplayedWorld summary;
  world::Tick last_command_tick = 0;
  bool ended = false;
};

class Replayer {
 public:
  explicit Replayer(const ReplayOptions& o)
      : o_(o), reader_(o.log_path), pool_(o.threads < 1 ? 1 : o.threads) {
    if (!o.kind.characters.empty()) throw Error("replay: the subscription must include everyone");
    reader_.allow_unfinished(o.allow_unfinished);
    summary_.data_dir = o.data_dir.empty() ? reader_.header().data_dir() : o.data_dir;
    if (summary_.data_dir.empty() || !std::filesystem::is_directory(summary_.data_dir))
      throw Error(o.log_path + ": data directory '" + summary_.data_dir +
                  "' does not exist (--data-dir DIR gives another)");
    libs_ = std::make_unique<Libraries>(summary_.data_dir);
    std::error_code ec;
    std::filesystem::create_directories(o.out_dir, ec);
    if (!std::filesystem::is_directory(o.out_dir)) throw Error("--out: cannot create " + o.out_dir);
  }

  ReplaySummary run() {
    v1::LogRecord r;
    while (reader_.next(r)) {
      at_ = reader_.records_read() - 1;
      apply(r);
    }
    // A log without its end (allow_unfinished): run each world through its last command.
    for (auto& [id, run] : runs_)
      if (!run.ended) finish(run, std::max(run.world->frame_tick(), run.last_command_tick));
    summary_.records = reader_.records_read();
    summary_.ended_cleanly = reader_.ended_cleanly();
    for (auto& [id, run] : runs_) summary_.worlds.push_back(run.summary);
    return summary_;
  }

 private:
  [[noreturn]] void fail(const std::string& why) const {
    throw Error(o_.log_path + ": record " + std::to_string(at_) + ": " + why);
  }
  void check(const std::string& error) const {
    if (!error.empty()) fail(error);
  }

  void apply(const v1::LogRecord& r) {
    switch (r.entry_case()) {
      case v1::LogRecord::kWorldCreated:
        return create(r.world_id(), r.world_created());
      case v1::LogRecord::kUpload:
        return upload(r.upload());
      case v1::LogRecord::kWorldEnd: {
        Run& run = find(r.world_id());
        if (r.world_end().last_tick() < run.world->frame_tick())
          fail("the world ends at tick " + std::to_string(r.world_end().last_tick()) +
               ", before its commands");
        run.summary.closed = r.world_end().closed();
        return finish(run, r.world_end().last_tick());
      }
      default:
        return command(r);
    }
  }

  void create(world::WorldId id, const v1::LoggedWorld& in) {
    if (id == 0 || runs_.count(id)) fail("world " + std::to_string(id) + " created twice");
    check(world::check_name("name", in.name()));
    world::WorldSettings s;
    s.tick_hz = in.tick_hz();
    s.max_characters = static_cast<int>(in.max_characters());
    s.half_extent = in.half_extent();
    s.max_commands_per_tick = static_cast<int>(in.max_commands_per_tick());
    s.rest_idle_characters = in.rest_idle_characters();
    check(world::check_world_settings(s));
    if (s.max_commands_per_tick < 1) fail("max_commands_per_tick: must be >= 1");
    Run& run = runs_[id];
    run.world = std::make_shared<world::World>(id, in.name(), s, &pool_);
    run.summary.id = id;
    run.summary.name = in.name();
    run.summary.file =
        (std::filesystem::path(o_.out_dir) / ("world-" + std::to_string(id) + ".frames")).string();
    run.frames = std::make_unique<FrameFile>(run.summary.file, o_.kind);
  }

  void upload(const v1::UploadClipRequest& req) {
    check(world::check_name("name", req.name()));
    std::shared_ptr<const Clip> clip;
    if (grpc::Status s = import_upload(req, clip); !s.ok())
      fail("upload '" + req.name() + "' does not import: " + s.error_message());
    if (!libs_->actions.add_upload(req.name(), clip))
      fail("upload '" + req.name() + "': the name is taken");
    libs_->action_libraries.add_upload(clip);
  }

  Run& find(world::WorldId id) {
    auto it = runs_.find(id);
    if (it == runs_.end()) fail("world " + std::to_string(id) + " was never created");
    if (it->second.ended) fail("world " + std::to_string(id) + " has ended");
    return it->second;
  }

  void advance(Run& run, world::Tick to) {
    while (run.world->frame_tick() < to) run.world->tick(run.frames.get());
  }

  void finish(Run& run, world::Tick last) {
    advance(run, last);
    run.frames->close();
    run.summary.last_tick = run.world->frame_tick();
    run.summary.frame_bytes = run.frames->written();
    run.ended = true;
    run.world.reset();  // its characters go now
  }

  const std::shared_ptr<const Model>& model_of(std::uint32_t character) {
    auto it = character_models_.find(character);
    if (it == character_models_.end()) fail("no character " + std::to_string(character));
    return it->second;
  }

  int segment(std::uint32_t character, std::uint32_t segment) {
    if (segment >= static_cast<std::uint32_t>(model_of(character)->segment_count()))
      fail("segment " + std::to_string(segment) + " is not one of the model's");
    return static_cast<int>(segment);
  }

  void command(const v1::LogRecord& r) {
    Run& run = find(r.world_id());
    const world::Tick tick = r.tick();
    if (tick <= run.world->frame_tick())
      fail("tick " + std::to_string(tick) + " is not after the world's last frame " +
           std::to_string(run.world->frame_tick()));
    advance(run, tick - 1);
    const world::InputLimits limits;
    world::Command cmd;
    switch (r.entry_case()) {
      case v1::LogRecord::kSpawn:
        cmd = spawn(run, r.spawn());
        break;
      case v1::LogRecord::kDespawn:
        model_of(r.despawn().character_id());
        cmd = world::DespawnCommand{r.despawn().character_id()};
        break;
      case v1::LogRecord::kAction:
        cmd = action(r.action());
        break;
      case v1::LogRecord::kImpulse: {
        const v1::LoggedImpulse& in = r.impulse();
        world::ImpulseCommand c;
        c.character = in.character_id();
        c.impulse.segment = segment(in.character_id(), in.segment());
        c.impulse.point = from_wire(in.point());
        c.impulse.impulse = from_wire(in.impulse());
        check(world::check_point(c.impulse.point, limits));
        check(world::check_impulse(c.impulse.impulse, limits));
        cmd = c;
        break;
      }
      case v1::LogRecord::kForce: {
        const v1::LoggedForce& in = r.force();
        world::ForceCommand c;
        c.character = in.character_id();
        c.force.segment = segment(in.character_id(), in.segment());
        c.force.point = from_wire(in.point());
        c.force.force = from_wire(in.force());
        c.force.duration = in.duration();
        check(world::check_point(c.force.point, limits));
        check(world::check_force(c.force.force, c.force.duration, limits));
        cmd = c;
        break;
      }
      case v1::LogRecord::kLoad: {
        const v1::LoggedLoad& in = r.load();
        model_of(in.character_id());
        world::Hand hand;
        if (grpc::Status s = check_hand(in.hand(), hand); !s.ok()) fail(s.error_message());
        if (in.mass() != 0.0) check(world::check_load_mass(in.mass(), limits));
        cmd = world::LoadCommand{in.character_id(), hand, in.mass()};
        break;
      }
      default:
        fail("unknown record kind " + std::to_string(r.entry_case()));
    }
    auto at = run.world->submit(std::move(cmd));
    if (!at || *at != tick)
      fail("the world took the command for tick " + (at ? std::to_string(*at) : "none") +
           ", the log says " + std::to_string(tick));
    run.last_command_tick = tick;
    ++run.summary.commands;
  }

  world::SpawnCommand spawn(Run& run, const v1::LoggedSpawn& in) {
    check(world::check_name("model", in.model()));
    check(world::check_heading(in.heading()));
    const Vec3 position = from_wire(in.position());
    check(world::check_spawn_position(position, run.world->settings().half_extent));
    if (in.character_id() == 0 || character_models_.count(in.character_id()))
      fail("character id " + std::to_string(in.character_id()) + " spawned twice");
    std::shared_ptr<const Model> model = libs_->models.get(in.model());
    if (!model) fail("model: no model '" + in.model() + "' in " + summary_.data_dir);
    world::SpawnResult built = world::build_character(libs_->factory, in.character_id(), model,
                                                      position, in.heading(), in.garment());
    if (built.problem != world::SpawnProblem::None) fail(built.message);
    // As the server's Spawn (character_requests.cpp): the synthesizer starts in `still`.
    try {
      const auto lib = libs_->action_libraries.for_model(model)->current();
      if (auto still = lib->find("still"))
        built.character->synth =
            std::make_unique<world::CharacterSynth>(*model, still, lib->longest_action());
    } catch (const Error&) {
      // The server spawned it without a synthesizer too (and logged why).
    }
    character_models_[in.character_id()] = model;
    return world::SpawnCommand{std::move(built.character)};
  }

  world::ActionRequestCommand action(const v1::LoggedAction& in) {
    const std::shared_ptr<const Model>& model = model_of(in.character_id());
    check(world::check_name("action", in.action()));
    std::string problem;
    std::shared_ptr<const synth::Action> resolved;
    try {
      resolved = libs_->action_libraries.resolve(model, in.action(), problem);
    } catch (const Error& e) {
      problem = e.what();
    }
    if (!resolved)
      fail("action '" + in.action() + "' does not resolve for model " + model->name +
           (problem.empty() ? "" : ": " + problem));
    world::ActionRequest req;
    req.action = in.action();
    req.transition = in.transition() == v1::TRANSITION_CONNECT ? world::Transition::Connect
                                                               : world::Transition::Blend;
    req.timing = in.timing() == v1::TIMING_IMMEDIATE ? world::Timing::Immediate
                                                     : world::Timing::AfterCurrent;
    req.resolved = std::move(resolved);
    return world::ActionRequestCommand{in.character_id(), std::move(req)};
  }

  const ReplayOptions& o_;
  CommandLogReader reader_;
  world::ThreadPool pool_;
  std::unique_ptr<Libraries> libs_;
  std::map<world::WorldId, Run> runs_;
  std::unordered_map<std::uint32_t, std::shared_ptr<const Model>> character_models_;
  ReplaySummary summary_;
  std::uint64_t at_ = 0;
};

}  // namespace

ReplaySummary replay_log(const ReplayOptions& options) { return Replayer(options).run(); }

}  // namespace kinedyn::net

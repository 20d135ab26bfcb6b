#include "net/command_recorder.hpp"

#include <chrono>

#include "net/log.hpp"
#include "net/wire.hpp"

namespace kinedyn::net {

namespace {

v1::LogRecord command(world::WorldId w, world::Tick t) {
  v1::LogRecord r;
  r.set_world_id(w);
  r.set_tick(t);
  return r;
}

}  // namespace

CommandRecorder::CommandRecorder(const ServerOptions& options, int threads)
    : path_(options.record_path) {
  v1::LogHeader h;
  h.set_format_version(kLogFormatVersion);
  h.set_writer("kinedyn-server");
  h.set_data_dir(options.data_dir);
  h.set_tick_hz(options.tick_hz);
  h.set_threads(static_cast<std::uint32_t>(threads));
  h.set_started_unix_ms(
      static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                     std::chrono::system_clock::now().time_since_epoch())
                                     .count()));
  writer_ = std::make_unique<CommandLogWriter>(options.record_path, h);
}

void CommandRecorder::write(v1::LogRecord& r) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!writer_) return;
  r.set_sequence(sequence_);
  if (!writer_->write(r)) {
    log(LogLevel::Error, "record_failed",
        {{"file", path_}, {"record", sequence_}, {"reason", "write failed; recording stopped"}});
    writer_.reset();
    return;
  }
  ++sequence_;
}

void CommandRecorder::world_created(const world::World& w) {
  v1::LogRecord r = command(w.id(), 0);
  v1::LoggedWorld* o = r.mutable_world_created();
  const world::WorldSettings& s = w.settings();
  o->set_name(w.name());
  o->set_tick_hz(s.tick_hz);
  o->set_max_characters(static_cast<std::uint32_t>(s.max_characters));
  o->set_half_extent(s.half_extent);
  o->set_max_commands_per_tick(static_cast<std::uint32_t>(s.max_commands_per_tick));
  o->set_rest_idle_characters(s.rest_idle_characters);
  write(r);
}

void CommandRecorder::spawn(world::WorldId w, world::Tick t, world::CharacterId id,
                            const v1::SpawnRequest& req) {
  v1::LogRecord r = command(w, t);
  v1::LoggedSpawn* o = r.mutable_spawn();
  o->set_character_id(id);
  o->set_model(req.model());
  *o->mutable_position() = req.position();
  o->set_heading(req.heading());
  o->set_garment(req.garment());
  write(r);
}

void CommandRecorder::despawn(world::WorldId w, world::Tick t, world::CharacterId id) {
  v1::LogRecord r = command(w, t);
  r.mutable_despawn()->set_character_id(id);
  write(r);
}

void CommandRecorder::action(world::WorldId w, world::Tick t, const v1::RequestActionRequest& req) {
  v1::LogRecord r = command(w, t);
  v1::LoggedAction* o = r.mutable_action();
  o->set_character_id(req.character_id());
  o->set_action(req.action());
  o->set_transition(req.transition());
  o->set_timing(req.timing());
  write(r);
}

void CommandRecorder::impulse(world::WorldId w, world::Tick t, const world::ImpulseCommand& c) {
  v1::LogRecord r = command(w, t);
  v1::LoggedImpulse* o = r.mutable_impulse();
  o->set_character_id(c.character);
  o->set_segment(static_cast<std::uint32_t>(c.impulse.segment));
  to_wire(c.impulse.point, o->mutable_point());
  to_wire(c.impulse.impulse, o->mutable_impulse());
  write(r);
}

void CommandRecorder::force(world::WorldId w, world::Tick t, const world::ForceCommand& c) {
  v1::LogRecord r = command(w, t);
  v1::LoggedForce* o = r.mutable_force();
  o->set_character_id(c.character);
  o->set_segment(static_cast<std::uint32_t>(c.force.segment));
  to_wire(c.force.point, o->mutable_point());
  to_wire(c.force.force, o->mutable_force());
  o->set_duration(c.force.duration);
  write(r);
}

void CommandRecorder::load(world::WorldId w, world::Tick t, const world::LoadCommand& c) {
  v1::LogRecord r = command(w, t);
  v1::LoggedLoad* o = r.mutable_load();
  o->set_character_id(c.character);
  o->set_hand(c.hand == world::Hand::Right ? v1::HAND_RIGHT : v1::HAND_LEFT);
  o->set_mass(c.mass);
  write(r);
}

void CommandRecorder::upload(const v1::UploadClipRequest& req) {
  v1::LogRecord r;
  *r.mutable_upload() = req;
  write(r);
}

void CommandRecorder::world_end(world::WorldId w, world::Tick last_tick, bool closed) {
  v1::LogRecord r = command(w, last_tick);
  r.mutable_world_end()->set_last_tick(last_tick);
  r.mutable_world_end()->set_closed(closed);
  write(r);
}

void CommandRecorder::finish() {
  v1::LogRecord r;
  r.mutable_end();
  write(r);
  std::lock_guard<std::mutex> lock(mutex_);
  writer_.reset();
}

}  // namespace kinedyn::net

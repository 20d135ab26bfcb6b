// GetStats: tick times from each world's TickStats, stream counters from its hub.
#include "net/requests.hpp"
#include "net/status.hpp"

namespace kinedyn::net {

namespace {

void fill_tick_time(const world::TickTimeSummary& s, v1::TickTime* out) {
  out->set_p50_ms(s.p50_ms);
  out->set_p99_ms(s.p99_ms);
  out->set_max_ms(s.max_ms);
  out->set_mean_ms(s.mean_ms);
  out->set_window(s.window);
  out->set_ticks(s.ticks);
  out->set_late_ticks(s.late_ticks);
}

}  // namespace

grpc::Status get_stats(ServerState& st, const Session&, const v1::GetStatsRequest& req,
                       v1::GetStatsResponse& resp) {
  std::vector<WorldEntry> worlds;
  {
    std::lock_guard<std::mutex> lock(st.mutex);
    if (req.world_id() != 0) {
      WorldEntry* w = nullptr;
      if (grpc::Status s = find_world_locked(st, req.world_id(), w); !s.ok()) return s;
      worlds.push_back(*w);
    } else {
      for (const auto& [id, w] : st.worlds) worlds.push_back(w);
    }
    resp.set_sessions(static_cast<std::uint32_t>(st.sessions.size()));
  }
  std::vector<double> all;
  world::TickTimeSummary totals;
  for (const WorldEntry& w : worlds) {
    v1::WorldStats* out = resp.add_worlds();
    const StreamCounters& c = w.hub->counters();
    out->set_world_id(w.world->id());
    out->set_name(w.world->name());
    out->set_tick(w.hub->last_tick());
    fill_tick_time(w.world->stats().summary(), out->mutable_tick_time());
    out->set_characters(w.world->character_count());
    out->set_garments(static_cast<std::uint32_t>(w.world->garment_count()));
    out->set_subscribers(w.hub->subscribers());
    out->set_subscription_kinds(w.hub->kinds());
    out->set_frames_encoded(w.hub->frames_encoded());
    out->set_frames_sent(c.frames_sent.load());
    out->set_frames_dropped(c.frames_dropped.load());
    out->set_bytes_sent(c.bytes_sent.load());
    out->set_commands_applied(w.world->commands_applied());
    w.world->stats().append_window(all, totals);
    resp.set_characters(resp.characters() + out->characters());
    resp.set_garments(resp.garments() + out->garments());
    resp.set_subscribers(resp.subscribers() + out->subscribers());
    resp.set_frames_sent(resp.frames_sent() + out->frames_sent());
    resp.set_frames_dropped(resp.frames_dropped() + out->frames_dropped());
    resp.set_bytes_sent(resp.bytes_sent() + out->bytes_sent());
    resp.set_commands_applied(resp.commands_applied() + out->commands_applied());
  }
  world::TickTimeSummary merged = world::TickStats::summarize(all);
  merged.ticks = totals.ticks;
  merged.late_ticks = totals.late_ticks;
  fill_tick_time(merged, resp.mutable_tick_time());
  resp.set_uptime_s(st.uptime_s());
  resp.set_threads(st.pool.size());
  return grpc::Status::OK;
}

}  // namespace kinedyn::net

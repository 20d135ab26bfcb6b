#include "net/world_hub.hpp"

#include <algorithm>

#include "net/status.hpp"

namespace kinedyn::net {

WorldHub::WorldHub(world::WorldId id, int max_subscribers, std::shared_ptr<FrameBufferPool> buffers,
                   std::shared_ptr<FrameSender> sender)
    : id_(id),
      max_subscribers_(max_subscribers),
      buffers_(std::move(buffers)),
      sender_(std::move(sender)) {
  members_.reserve(max_subscribers);
  offers_.reserve(max_subscribers);
  kicks_.reserve(max_subscribers);
}

grpc::Status WorldHub::add(const std::shared_ptr<FrameStream>& stream) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_) return not_found("world_id: world " + std::to_string(id_) + " has closed");
  // Its session may have closed since join_world: end_session, which ends the session's streams
  // under this lock, runs after the flag is set, so a stream is either ended by it or refused.
  if (stream->owner_closed()) return session_closed(stream->owner());
  if (static_cast<int>(members_.size()) >= max_subscribers_)
    return resource_exhausted("subscribers per world: world " + std::to_string(id_) + " has " +
                              std::to_string(members_.size()) + " of " +
                              std::to_string(max_subscribers_));
  KindSlot* slot = nullptr;
  for (auto& s : slots_)
    if (s->encoder->kind() == stream->kind()) slot = s.get();
  if (!slot) {
    slots_.push_back(std::make_unique<KindSlot>());
    slot = slots_.back().get();
    slot->encoder = std::make_unique<FrameEncoder>(stream->kind());
  }
  ++slot->users;
  stream->set_counters(counters_);
  members_.push_back({stream, slot});
  return grpc::Status::OK;
}

void WorldHub::remove(const FrameStream* stream) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = std::find_if(members_.begin(), members_.end(),
                         [&](const Member& m) { return m.stream.get() == stream; });
  if (it == members_.end()) return;
  KindSlot* slot = it->slot;
  members_.erase(it);
  if (--slot->users == 0)
    slots_.erase(std::find_if(slots_.begin(), slots_.end(),
                              [&](const std::unique_ptr<KindSlot>& s) { return s.get() == slot; }));
}

int WorldHub::end_all(const grpc::Status& status) {
  std::vector<Member> members;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
    members.swap(members_);
    slots_.clear();
  }
  for (auto& m : members) m.stream->end(status);
  return static_cast<int>(members.size());
}

int WorldHub::end_session(std::uint64_t owner, const grpc::Status& status) {
  std::vector<std::shared_ptr<FrameStream>> ending;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Member& m : members_)
      if (m.stream->owner() == owner) ending.push_back(m.stream);
  }
  // Each leaves the hub from its own OnDone (remove), as a cancelled stream does.
  for (auto& s : ending) s->end(status);
  return static_cast<int>(ending.size());
}

int WorldHub::subscribers() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(members_.size());
}

int WorldHub::kinds() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(slots_.size());
}

void WorldHub::on_frame(const world::World& world) {
  last_tick_.store(world.frame_tick(), std::memory_order_relaxed);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (members_.empty()) return;  // nobody reads: nothing to encode
    for (auto& slot : slots_) {
      slot->frame = buffers_->acquire();
      slot->encoder->encode(world, slot->frame.mutable_bytes());
      frames_encoded_.fetch_add(1, std::memory_order_relaxed);
    }
    for (const Member& m : members_) offers_.push_back({m.stream, m.slot->frame});
    for (auto& slot : slots_) slot->frame.reset();
  }
  // Offer outside the lock: a stream's write may complete (and the stream leave) meanwhile.
  for (Offer& o : offers_)
    if (o.stream->offer(o.frame)) kicks_.push_back(o.stream);
  offers_.clear();
  if (sender_) {
    sender_->kick(kicks_);
  } else {
    for (auto& s : kicks_) s->kick();
    kicks_.clear();
  }
}

}  // namespace kinedyn::net

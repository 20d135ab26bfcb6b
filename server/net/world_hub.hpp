#pragma once
// The streaming side of one world (DESIGN.md, data flow of one tick, step 5): the streams that
// read it, grouped by subscription kind; every tick each kind's frame is encoded once and the
// same bytes are offered to every stream of that kind.  It is the world's FrameListener, so it
// runs on the tick thread; streams join and leave from request threads.
#include <grpcpp/support/status.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <vector>

#include "core/world/world.hpp"
#include "net/frame_encoder.hpp"
#include "net/frame_sender.hpp"
#include "net/frame_stream.hpp"

namespace kinedyn::net {

class WorldHub : public world::FrameListener {
 public:
  /// `sender` starts the writes (nullptr: on the tick thread, for benchmarks and tests).
  WorldHub(world::WorldId id, int max_subscribers, std::shared_ptr<FrameBufferPool> buffers,
           std::shared_ptr<FrameSender> sender);

  /// Adds a stream (its kind already set).  RESOURCE_EXHAUSTED at the subscriber limit,
  /// NOT_FOUND once the world has closed.
  grpc::Status add(const std::shared_ptr<FrameStream>& stream);
  void remove(const FrameStream* stream);
  /// Ends every stream with `status` and refuses new ones; returns how many were ended.
  int end_all(const grpc::Status& status);
  /// Ends the streams session `owner` opened with `status`; returns how many.
  int end_session(std::uint64_t owner, const grpc::Status& status);

  void on_frame(const world::World& world) override;

  int subscribers() const;
  int kinds() const;
  world::Tick last_tick() const { return last_tick_.load(std::memory_order_relaxed); }
  std::uint64_t frames_encoded() const { return frames_encoded_.load(std::memory_order_relaxed); }
  const StreamCounters& counters() const { return *counters_; }

 private:
  struct KindSlot {
    std::unique_ptr<FrameEncoder> encoder;
    int users = 0;
    FrameRef frame;
  };
  struct Member {
    std::shared_ptr<FrameStream> stream;
    KindSlot* slot;
  };
  struct Offer {
    std::shared_ptr<FrameStream> stream;
    FrameRef frame;
  };

  const world::WorldId id_;
  const int max_subscribers_;
  std::shared_ptr<FrameBufferPool> buffers_;
  std::shared_ptr<FrameSender> sender_;
  std::shared_ptr<StreamCounters> counters_ = std::make_shared<StreamCounters>();

  mutable std::mutex mutex_;
  bool closed_ = false;
  std::vector<Member> members_;
  std::vector<std::unique_ptr<KindSlot>> slots_;
  std::vector<Offer> offers_;                        // tick thread only; capacity max_subscribers
  std::vector<std::shared_ptr<FrameStream>> kicks_;  // tick thread only

  std::atomic<world::Tick> last_tick_{0};
  std::atomic<std::uint64_t> frames_encoded_{0};
};

}  // namespace kinedyn::net

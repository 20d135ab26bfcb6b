#pragma once
// The sending side of one stream that reads a world (StreamFrames or Play): a bounded queue of
// frames and the one-write-in-flight discipline of the gRPC callback API.
//
// The tick thread offers every frame; when the queue is full the oldest queued frame is dropped
// and counted, and the count goes out with the next frame this stream sends (frames_dropped,
// appended to the shared bytes), so a slow reader costs frames, never the tick and never
// unbounded memory.  Play's command results (messages) go out before queued frames.
#include <grpcpp/support/byte_buffer.h>
#include <grpcpp/support/status.h>

#include <atomic>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "net/frame_buffer.hpp"
#include "net/session_activity.hpp"
#include "net/subscription.hpp"

namespace kinedyn::net {

/// Counters a stream adds to (its world hub's totals).
struct StreamCounters {
  std::atomic<std::uint64_t> frames_sent{0};
  std::atomic<std::uint64_t> frames_dropped{0};
  std::atomic<std::uint64_t> bytes_sent{0};
};

class FrameStream {
 public:
  /// `wrap_for_play`: frames are sent as PlayResponse.frame (field 1) rather than bare Frames.
  FrameStream(int queue_frames, bool wrap_for_play);
  virtual ~FrameStream() = default;
  FrameStream(const FrameStream&) = delete;
  FrameStream& operator=(const FrameStream&) = delete;

  /// Set before the stream is added to a hub, never changed afterwards.
  void set_kind(SubscriptionKind kind) { kind_ = std::move(kind); }
  const SubscriptionKind& kind() const { return kind_; }
  void set_counters(std::shared_ptr<StreamCounters> c) { counters_ = std::move(c); }
  /// The session that opened the stream (set before it is added to a hub): a delivered frame
  /// is a sign of its life, and the idle reaper ends its streams (WorldHub::end_session).
  void set_owner(std::uint64_t session, std::shared_ptr<SessionActivity> activity) {
    owner_ = session;
    activity_ = std::move(activity);
  }
  std::uint64_t owner() const { return owner_; }
  bool owner_closed() const { return activity_ && activity_->closed(); }

  /// Tick thread: queue a frame (dropping the oldest when full).  Returns true when the stream
  /// is idle and needs kick() to start sending (once, until kick() runs).
  bool offer(const FrameRef& frame);
  /// Starts sending what is queued if nothing is in flight (the frame sender's thread).
  void kick();
  /// Ends the stream with `status` once the write in flight (if any) completes; queued frames
  /// are discarded.  Idempotent: the first status wins.
  void end(grpc::Status status);

  std::uint64_t frames_dropped_total() const;

 protected:
  /// Queues an already serialized message (Play: a PlayResponse with a result).  Returns the
  /// number of messages waiting, or -1 when the stream is ending.
  int offer_message(std::string bytes);

  // For the reactor's callbacks.
  void write_done(bool ok);
  void cancelled();
  void done();

  virtual void start_write(const grpc::ByteBuffer* buffer) = 0;
  virtual void start_finish(grpc::Status status) = 0;
  /// After a message left the queue (Play resumes reading below a threshold).  Called without
  /// the stream's lock.
  virtual void message_sent(int /*waiting*/) {}

 private:
  void pump(std::unique_lock<std::mutex>& lock);
  void build_frame_buffer(const FrameRef& frame);

  SubscriptionKind kind_;
  std::shared_ptr<StreamCounters> counters_;
  std::uint64_t owner_ = 0;
  std::shared_ptr<SessionActivity> activity_;
  const bool wrap_for_play_;

  mutable std::mutex mutex_;
  std::vector<FrameRef> ring_;
  std::size_t head_ = 0, count_ = 0;
  std::deque<std::string> messages_;
  bool writing_ = false, finishing_ = false, finished_ = false, done_ = false;
  bool kick_pending_ = false;
  grpc::Status finish_status_;
  std::uint32_t dropped_since_sent_ = 0;
  std::uint64_t dropped_total_ = 0;
  grpc::ByteBuffer out_;  // the write in flight
};

}  // namespace kinedyn::net

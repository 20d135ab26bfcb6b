#include "net/frame_stream.hpp"

#include "net/status.hpp"

namespace kinedyn::net {

namespace {

// Protobuf wire format: a varint, and the tags of Frame.frames_dropped (15) and
// .frames_dropped_total (16), and of PlayResponse.frame (1), all varint or length-delimited.
std::size_t put_varint(unsigned char* p, std::uint64_t v) {
  std::size_t n = 0;
  while (v >= 0x80) {
    p[n++] = static_cast<unsigned char>(v | 0x80);
    v >>= 7;
  }
  p[n++] = static_cast<unsigned char>(v);
  return n;
}
constexpr std::uint64_t kTagFramesDropped = (15 << 3) | 0;
constexpr std::uint64_t kTagFramesDroppedTotal = (16 << 3) | 0;
constexpr std::uint64_t kTagPlayFrame = (1 << 3) | 2;

}  // namespace

FrameStream::FrameStream(int queue_frames, bool wrap_for_play)
    : wrap_for_play_(wrap_for_play), ring_(queue_frames > 0 ? queue_frames : 1) {}

std::uint64_t FrameStream::frames_dropped_total() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_total_;
}

bool FrameStream::offer(const FrameRef& frame) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (finishing_ || done_) return false;
  if (count_ == ring_.size()) {
    ring_[head_].reset();
    head_ = (head_ + 1) % ring_.size();
    --count_;
    ++dropped_since_sent_;
    ++dropped_total_;
    if (counters_) counters_->frames_dropped.fetch_add(1, std::memory_order_relaxed);
  }
  ring_[(head_ + count_) % ring_.size()] = frame;
  ++count_;
  // Starting the write is left to the caller (the frame sender's thread): gRPC may do the
  // transport's work inline in StartWrite, which must not land on the tick.
  if (writing_ || kick_pending_) return false;
  kick_pending_ = true;
  return true;
}

void FrameStream::kick() {
  std::unique_lock<std::mutex> lock(mutex_);
  kick_pending_ = false;
  pump(lock);
}

int FrameStream::offer_message(std::string bytes) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (finishing_ || done_) return -1;
  messages_.push_back(std::move(bytes));
  const int waiting = static_cast<int>(messages_.size());
  pump(lock);
  return waiting;
}

void FrameStream::end(grpc::Status status) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (finishing_ || done_) return;
  finishing_ = true;
  finish_status_ = std::move(status);
  for (auto& f : ring_) f.reset();
  count_ = 0;
  messages_.clear();
  pump(lock);
}

void FrameStream::write_done(bool ok) {
  if (ok && activity_) activity_->touch();  // the client read what was sent before
  std::unique_lock<std::mutex> lock(mutex_);
  writing_ = false;
  out_.Clear();
  if (!ok && !finishing_) {
    // The client went away mid-write: nothing more can be sent.
    finishing_ = true;
    finish_status_ = grpc::Status(grpc::StatusCode::CANCELLED, "stream closed by the client");
  }
  pump(lock);
}

void FrameStream::cancelled() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!finishing_) {
    finishing_ = true;
    finish_status_ = grpc::Status(grpc::StatusCode::CANCELLED, "cancelled by the client");
  }
  pump(lock);
}

void FrameStream::done() {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ = true;
  for (auto& f : ring_) f.reset();
  count_ = 0;
  messages_.clear();
}

void FrameStream::build_frame_buffer(const FrameRef& frame) {
  unsigned char tail[24];
  std::size_t tail_len = 0;
  if (dropped_since_sent_ > 0) {
    tail_len += put_varint(tail + tail_len, kTagFramesDropped);
    tail_len += put_varint(tail + tail_len, dropped_since_sent_);
  }
  if (dropped_total_ > 0) {
    tail_len += put_varint(tail + tail_len, kTagFramesDroppedTotal);
    tail_len += put_varint(tail + tail_len, dropped_total_);
  }
  dropped_since_sent_ = 0;
  grpc::Slice slices[3];
  std::size_t n = 0;
  const std::size_t frame_len = frame.bytes().size() + tail_len;
  if (wrap_for_play_) {
    unsigned char prefix[12];
    std::size_t len = put_varint(prefix, kTagPlayFrame);
    len += put_varint(prefix + len, frame_len);
    slices[n++] = grpc::Slice(prefix, len);
  }
  slices[n++] = frame.slice();
  if (tail_len > 0) slices[n++] = grpc::Slice(tail, tail_len);
  out_ = grpc::ByteBuffer(slices, n);
  if (counters_) {
    counters_->frames_sent.fetch_add(1, std::memory_order_relaxed);
    counters_->bytes_sent.fetch_add(out_.Length(), std::memory_order_relaxed);
  }
}

void FrameStream::pump(std::unique_lock<std::mutex>& lock) {
  if (writing_ || finished_ || done_) return;
  if (finishing_) {
    finished_ = true;
    grpc::Status status = finish_status_;
    lock.unlock();
    start_finish(std::move(status));
    return;
  }
  if (!messages_.empty()) {
    grpc::Slice s(messages_.front());
    messages_.pop_front();
    const int waiting = static_cast<int>(messages_.size());
    out_ = grpc::ByteBuffer(&s, 1);
    writing_ = true;
    lock.unlock();
    start_write(&out_);
    message_sent(waiting);
    return;
  }
  if (count_ > 0) {
    FrameRef frame = std::move(ring_[head_]);
    head_ = (head_ + 1) % ring_.size();
    --count_;
    build_frame_buffer(frame);
    writing_ = true;
    lock.unlock();
    start_write(&out_);
  }
}

}  // namespace kinedyn::net

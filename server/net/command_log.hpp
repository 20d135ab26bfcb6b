#pragma once
// The command log's file format (proto/kinedyn/v1/record.proto): a magic and a version, then
// length-prefixed, CRC-checked protobuf chunks, the first a LogHeader, then LogRecords up to the
// `end` record.  The writer is kinedyn-server's --record (command_recorder.hpp); the reader is
// the replay (replay.hpp).  A bad file is an Error naming the byte offset and the reason.
#include <cstdint>
#include <cstdio>
#include <string>

#include "kinedyn/v1/record.pb.h"

namespace kinedyn::net {

inline constexpr char kLogMagic[8] = {'K', 'D', 'Y', 'N', 'L', 'O', 'G', '\n'};
inline constexpr std::uint32_t kLogFormatVersion = 1;
/// The largest chunk a reader accepts (an upload is at most max_clip_bytes, 4 MiB by default).
inline constexpr std::uint32_t kLogMaxChunkBytes = 1u << 30;

/// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320), as zlib's crc32.
std::uint32_t crc32(const void* data, std::size_t size);

/// Appends chunks to a file.  Not thread-safe (the recorder serializes its callers).
class CommandLogWriter {
 public:
  /// Creates (truncates) `path` and writes the magic, the version and `header`; Error if the
  /// file cannot be written.
  CommandLogWriter(const std::string& path, const v1::LogHeader& header);
  ~CommandLogWriter();
  CommandLogWriter(const CommandLogWriter&) = delete;
  CommandLogWriter& operator=(const CommandLogWriter&) = delete;

  /// Writes one record and flushes it to the kernel (a crash loses nothing written); false
  /// when the write failed.
  bool write(const v1::LogRecord& record);
  void close();

 private:
  bool write_chunk(const std::string& payload);
  std::FILE* file_ = nullptr;
  std::string path_;
  std::string scratch_;
};

/// Reads a whole log into memory and hands out its records in order.
class CommandLogReader {
 public:
  /// Reads `path`, checks the magic and version and parses the header; Error otherwise.
  explicit CommandLogReader(const std::string& path);

  const v1::LogHeader& header() const { return header_; }
  /// The next record; false after the `end` record.  Error on a truncated or corrupt chunk, on
  /// a file that ends without `end` (unless allow_unfinished), or on bytes after `end`.
  bool next(v1::LogRecord& record);
  /// Replay a log whose server did not stop cleanly: its end is treated as `end`, provided it
  /// stops on a chunk boundary.
  void allow_unfinished(bool allow) { allow_unfinished_ = allow; }
  bool ended_cleanly() const { return ended_cleanly_; }
  std::uint64_t records_read() const { return records_; }

 private:
  bool next_chunk(std::string_view& payload);
  std::string where() const;

  std::string path_;
  std::string bytes_;
  std::size_t offset_ = 0;
  std::uint64_t records_ = 0;
  v1::LogHeader header_;
  bool done_ = false;
  bool ended_cleanly_ = false;
  bool allow_unfinished_ = false;
};

}  // namespace kinedyn::net

#include "net/command_log.hpp"

#include <array>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/common/error.hpp"

namespace kinedyn::net {

namespace {

std::array<std::uint32_t, 256> crc_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}

void put_u32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xffu));
}

std::uint32_t get_u32(const char* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i)
    v |= static_cast<std::uint32_t>(static_cast<unsigned char>(p[i])) << (8 * i);
  return v;
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t size) {
  static const std::array<std::uint32_t, 256> table = crc_table();
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint32_t c = 0xffffffffu;
  for (std::size_t i = 0; i < size; ++i) c = table[(c ^ p[i]) & 0xffu] ^ (c >> 8);
  return c ^ 0xffffffffu;
}

// ---- writing ---------------------------------------------------------------------------------

CommandLogWriter::CommandLogWriter(const std::string& path, const v1::LogHeader& header)
    : path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw Error("--record: cannot create " + path + ": " + std::strerror(errno));
  std::string start(kLogMagic, sizeof kLogMagic);
  put_u32(start, kLogFormatVersion);
  if (std::fwrite(start.data(), 1, start.size(), file_) != start.size() ||
      !write_chunk(header.SerializeAsString())) {
    std::fclose(file_);
    file_ = nullptr;
    throw Error("--record: cannot write " + path);
  }
}

CommandLogWriter::~CommandLogWriter() { close(); }

void CommandLogWriter::close() {
  if (file_) std::fclose(file_);
  file_ = nullptr;
}

bool CommandLogWriter::write_chunk(const std::string& payload) {
  scratch_.clear();
  put_u32(scratch_, static_cast<std::uint32_t>(payload.size()));
  put_u32(scratch_, crc32(payload.data(), payload.size()));
  scratch_ += payload;
  return std::fwrite(scratch_.data(), 1, scratch_.size(), file_) == scratch_.size() &&
         std::fflush(file_) == 0;
}

bool CommandLogWriter::write(const v1::LogRecord& record) {
  if (!file_) return false;
  return write_chunk(record.SerializeAsString());
}

// ---- reading ---------------------------------------------------------------------------------

CommandLogReader::CommandLogReader(const std::string& path) : path_(path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot read the command log");
  std::ostringstream s;
  s << in.rdbuf();
  bytes_ = s.str();
  if (bytes_.size() < sizeof kLogMagic ||
      std::memcmp(bytes_.data(), kLogMagic, sizeof kLogMagic) != 0)
    throw Error(path + ": not a kinedyn command log (no KDYNLOG magic at byte 0)");
  if (bytes_.size() < sizeof kLogMagic + 4)
    throw Error(path + ": truncated: the file ends inside the format version (byte 8)");
  const std::uint32_t version = get_u32(bytes_.data() + sizeof kLogMagic);
  if (version != kLogFormatVersion)
    throw Error(path + ": command log format version " + std::to_string(version) +
                "; this build reads version " + std::to_string(kLogFormatVersion));
  offset_ = sizeof kLogMagic + 4;
  std::string_view payload;
  if (!next_chunk(payload))
    throw Error(path + ": truncated: no header after the version (byte 12)");
  if (!header_.ParseFromArray(payload.data(), static_cast<int>(payload.size())))
    throw Error(path + ": corrupt: the header (byte 12) does not parse");
  if (header_.format_version() != kLogFormatVersion)
    throw Error(path + ": corrupt: the header says format version " +
                std::to_string(header_.format_version()) + ", the file " + std::to_string(version));
}

std::string CommandLogReader::where() const {
  return path_ + ": record " + std::to_string(records_) + " at byte " + std::to_string(offset_);
}

// false at the end of the file (exactly on a chunk boundary).
bool CommandLogReader::next_chunk(std::string_view& payload) {
  const std::size_t left = bytes_.size() - offset_;
  if (left == 0) return false;
  if (left < 8)
    throw Error(where() + ": truncated: the file ends inside a chunk's length and CRC (" +
                std::to_string(left) + " of 8 bytes)");
  const std::uint32_t size = get_u32(bytes_.data() + offset_);
  const std::uint32_t crc = get_u32(bytes_.data() + offset_ + 4);
  if (size > kLogMaxChunkBytes)
    throw Error(where() + ": corrupt: a chunk of " + std::to_string(size) +
                " bytes (the limit is " + std::to_string(kLogMaxChunkBytes) + ")");
  if (size > left - 8)
    throw Error(where() + ": truncated: the chunk holds " + std::to_string(size) +
                " bytes, the file " + std::to_string(left - 8) + " more");
  payload = std::string_view(bytes_.data() + offset_ + 8, size);
  if (crc32(payload.data(), payload.size()) != crc)
    throw Error(where() + ": corrupt: CRC mismatch");
  offset_ += 8 + size;
  return true;
}

bool CommandLogReader::next(v1::LogRecord& record) {
  if (done_) return false;
  const std::size_t at = offset_;
  std::string_view payload;
  if (!next_chunk(payload)) {
    if (!allow_unfinished_)
      throw Error(path_ + ": truncated: the log ends after " + std::to_string(records_) +
                  " records at byte " + std::to_string(at) +
                  " without its end record (the server did not stop cleanly; --partial "
                  "replays what is there)");
    done_ = true;
    return false;
  }
  if (!record.ParseFromArray(payload.data(), static_cast<int>(payload.size())))
    throw Error(path_ + ": record " + std::to_string(records_) + " at byte " + std::to_string(at) +
                ": corrupt: does not parse as a LogRecord");
  if (record.sequence() != records_)
    throw Error(path_ + ": record " + std::to_string(records_) + " at byte " + std::to_string(at) +
                ": corrupt: sequence number " + std::to_string(record.sequence()));
  ++records_;
  if (record.entry_case() == v1::LogRecord::kEnd) {
    done_ = true;
    ended_cleanly_ = true;
    if (offset_ != bytes_.size())
      throw Error(path_ + ": corrupt: " + std::to_string(bytes_.size() - offset_) +
                  " bytes after the end record (byte " + std::to_string(offset_) + ")");
    return false;
  }
  if (record.entry_case() == v1::LogRecord::ENTRY_NOT_SET)
    throw Error(path_ + ": record " + std::to_string(records_ - 1) + " at byte " +
                std::to_string(at) + ": corrupt: an empty record");
  return true;
}

}  // namespace kinedyn::net

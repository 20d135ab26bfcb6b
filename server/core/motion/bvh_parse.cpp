// BVH text → Bvh (bvh.hpp).  A tokenizer that remembers line numbers, a recursive-descent
// parser for HIERARCHY, and a line-by-line reader for MOTION (one frame per line, as every
// exporter writes it), so that a wrong value count names the offending line.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <fstream>
#include <sstream>
#include <string_view>

#include "core/common/error.hpp"
#include "core/motion/bvh.hpp"

namespace kinedyn {

namespace {

struct Token {
  std::string_view text;
  int line;
};

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}

std::vector<Token> tokenize(const std::string& text) {
  std::vector<Token> out;
  int line = 1;
  size_t i = 0;
  const size_t n = text.size();
  while (i < n) {
    if (text[i] == '\n') {
      ++line, ++i;
      continue;
    }
    if (is_space(text[i])) {
      ++i;
      continue;
    }
    const size_t start = i;
    while (i < n && !is_space(text[i])) ++i;
    out.push_back({std::string_view(text).substr(start, i - start), line});
  }
  return out;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

bool parse_channel(std::string_view s, BvhChannel& c) {
  static const char* names[] = {"Xposition", "Yposition", "Zposition",
                                "Xrotation", "Yrotation", "Zrotation"};
  for (int k = 0; k < 6; ++k)
    if (iequals(s, names[k])) return c = static_cast<BvhChannel>(k), true;
  return false;
}

class Parser {
 public:
  Parser(const std::string& text, const std::string& source)
      : source_(source), tokens_(tokenize(text)) {
    last_line_ = 1 + static_cast<int>(std::count(text.begin(), text.end(), '\n'));
    if (!text.empty() && text.back() == '\n') --last_line_;
  }

  Bvh parse() {
    Bvh bvh;
    bvh.source = source_;
    expect_keyword("HIERARCHY");
    if (at_end() || !iequals(peek().text, "ROOT")) {
      const int line = at_end() ? last_line_ : peek().line;
      fail(line, "empty hierarchy: expected ROOT after HIERARCHY");
    }
    next();
    parse_joint(bvh, -1, false);
    if (!at_end() && iequals(peek().text, "ROOT"))
      fail(peek().line, "more than one ROOT joint is not supported");
    expect_keyword("MOTION");
    parse_motion(bvh);
    return bvh;
  }

 private:
  [[noreturn]] void fail(int line, const std::string& reason) const {
    throw input_error(source_, line, reason);
  }
  bool at_end() const { return pos_ >= tokens_.size(); }
  const Token& peek() const { return tokens_[pos_]; }
  const Token& next(const char* what = "more input") {
    if (at_end()) fail(last_line_, std::string("unexpected end of file: expected ") + what);
    return tokens_[pos_++];
  }
  void expect_keyword(const char* kw) {
    const Token& t = next(kw);
    if (!iequals(t.text, kw))
      fail(t.line, "expected '" + std::string(kw) + "', found '" + std::string(t.text) + "'");
  }

  double number(const Token& t, const char* what) const {
    std::string_view s = t.text;
    if (!s.empty() && s[0] == '+') s.remove_prefix(1);
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec == std::errc::result_out_of_range)
      fail(t.line, std::string(what) + " '" + std::string(t.text) + "' is out of range");
    if (ec != std::errc() || ptr != s.data() + s.size())
      fail(t.line,
           std::string("expected a number for ") + what + ", found '" + std::string(t.text) + "'");
    if (!is_finite(v))
      fail(t.line, std::string(what) + " is NaN or Inf ('" + std::string(t.text) + "')");
    return v;
  }

  int integer(const Token& t, const char* what) const {
    int v = 0;
    const auto [ptr, ec] = std::from_chars(t.text.data(), t.text.data() + t.text.size(), v);
    if (ec != std::errc() || ptr != t.text.data() + t.text.size())
      fail(t.line, std::string("expected an integer for ") + what + ", found '" +
                       std::string(t.text) + "'");
    return v;
  }

  Vec3 offset() {
    Vec3 v;
    for (int k = 0; k < 3; ++k) v[k] = number(next("an OFFSET value"), "OFFSET value");
    return v;
  }

  /// After ROOT / JOINT: the name (every token up to '{' on the same line), then the body.
  void parse_joint(Bvh& bvh, int parent, bool end_site) {
    BvhJoint j;
    j.parent = parent;
    j.end_site = end_site;
    const int line = at_end() ? last_line_ : peek().line;
    j.line = line;
    if (end_site) {
      j.name = bvh.joints[parent].name + "_End";
    } else {
      std::string name;
      while (!at_end() && peek().line == line && peek().text != "{") {
        if (!name.empty()) name += ' ';
        name += std::string(next().text);
      }
      if (name.empty()) fail(line, "joint without a name");
      j.name = name;
    }
    if (bvh.find(j.name) >= 0) fail(line, "duplicate joint name '" + j.name + "'");
    const Token& open = next("'{'");
    if (open.text != "{")
      fail(open.line,
           "expected '{' after joint '" + j.name + "', found '" + std::string(open.text) + "'");

    const int index = static_cast<int>(bvh.joints.size());
    bvh.joints.push_back(j);
    bool has_offset = false, has_channels = false, has_children = false;
    for (;;) {
      const Token& t = next("'}'");
      if (t.text == "}") break;
      if (iequals(t.text, "OFFSET")) {
        if (has_offset) fail(t.line, "second OFFSET in joint '" + j.name + "'");
        bvh.joints[index].offset = offset();
        has_offset = true;
      } else if (iequals(t.text, "CHANNELS")) {
        if (end_site) fail(t.line, "an End Site has no channels");
        if (has_channels) fail(t.line, "second CHANNELS in joint '" + j.name + "'");
        const int n = integer(next("a channel count"), "the channel count");
        if (n < 0 || n > 6) fail(t.line, "a joint has 0 to 6 channels, found " + std::to_string(n));
        std::vector<BvhChannel> channels;
        for (int k = 0; k < n; ++k) {
          const Token& c = next("a channel name");
          BvhChannel ch;
          if (!parse_channel(c.text, ch))
            fail(c.line, "unknown channel '" + std::string(c.text) +
                             "' (expected Xposition, Yposition, Zposition, Xrotation, Yrotation, "
                             "Zrotation)");
          for (BvhChannel prev : channels)
            if (prev == ch) fail(c.line, "channel '" + std::string(c.text) + "' repeated");
          channels.push_back(ch);
        }
        bvh.joints[index].channels = std::move(channels);
        bvh.joints[index].first_channel = bvh.channel_count;
        bvh.channel_count += n;
        has_channels = true;
      } else if (iequals(t.text, "JOINT")) {
        if (end_site) fail(t.line, "an End Site has no child joints");
        if (!has_offset) fail(t.line, "joint '" + j.name + "' has no OFFSET");
        parse_joint(bvh, index, false);
        has_children = true;
      } else if (iequals(t.text, "End")) {
        if (end_site) fail(t.line, "an End Site has no child joints");
        const Token& site = next("'Site'");
        if (!iequals(site.text, "Site")) fail(site.line, "expected 'End Site'");
        parse_joint(bvh, index, true);
        has_children = true;
      } else {
        fail(t.line, "unexpected '" + std::string(t.text) + "' in joint '" + j.name +
                         "' (expected OFFSET, CHANNELS, JOINT, End Site or '}')");
      }
    }
    if (!has_offset) fail(line, "joint '" + j.name + "' has no OFFSET");
    if (!end_site && !has_channels) fail(line, "joint '" + j.name + "' has no CHANNELS");
    (void)has_children;
  }

  void parse_motion(Bvh& bvh) {
    if (bvh.channel_count == 0) fail(bvh.joints[0].line, "the hierarchy has no channels");
    const Token& frames_kw = next("'Frames:'");
    if (!iequals(frames_kw.text, "Frames:"))
      fail(frames_kw.line, "expected 'Frames:', found '" + std::string(frames_kw.text) + "'");
    const Token& count = next("a frame count");
    bvh.frame_count = integer(count, "Frames");
    if (bvh.frame_count < 1)
      fail(count.line, "Frames must be at least 1, found " + std::to_string(bvh.frame_count));
    const Token& frame_kw = next("'Frame Time:'");
    if (!iequals(frame_kw.text, "Frame"))
      fail(frame_kw.line, "expected 'Frame Time:', found '" + std::string(frame_kw.text) + "'");
    const Token& time_kw = next("'Frame Time:'");
    if (!iequals(time_kw.text, "Time:"))
      fail(time_kw.line, "expected 'Frame Time:', found '" + std::string(frame_kw.text) + " " +
                             std::string(time_kw.text) + "'");
    const Token& dt = next("the frame time");
    bvh.frame_time = number(dt, "Frame Time");
    if (!(bvh.frame_time > 0))
      fail(dt.line, "Frame Time must be > 0, found " + std::string(dt.text));

    const int nc = bvh.channel_count;
    // Rows for the frames the rest of the file can hold, not for what 'Frames:' claims: a short
    // file claiming two billion frames is an error below, not a 100 GB allocation first.
    const std::size_t holdable = (tokens_.size() - pos_) / static_cast<std::size_t>(nc);
    bvh.motion.resize(static_cast<Eigen::Index>(std::min<std::size_t>(
                          static_cast<std::size_t>(bvh.frame_count), holdable)),
                      nc);
    int frame = 0;
    while (!at_end()) {
      const int line = peek().line;
      if (frame == bvh.frame_count)
        fail(line, "more frame lines than 'Frames: " + std::to_string(bvh.frame_count) + "'");
      if (frame == bvh.motion.rows()) {  // fewer values left than one more whole frame
        int k = 0;
        while (!at_end() && peek().line == line) next(), ++k;
        fail(line, "frame " + std::to_string(frame) + " has " + std::to_string(k) +
                       " values; the hierarchy has " + std::to_string(nc) + " channels");
      }
      int k = 0;
      while (!at_end() && peek().line == line) {
        const Token& t = next();
        if (k >= nc) {
          int extra = 1;
          while (!at_end() && peek().line == line) next(), ++extra;
          fail(line, "frame " + std::to_string(frame) + " has " + std::to_string(nc + extra) +
                         " values; the hierarchy has " + std::to_string(nc) + " channels");
        }
        bvh.motion(frame, k++) = number(t, "channel value");
      }
      if (k != nc)
        fail(line, "frame " + std::to_string(frame) + " has " + std::to_string(k) +
                       " values; the hierarchy has " + std::to_string(nc) + " channels");
      ++frame;
    }
    if (frame < bvh.frame_count)
      fail(last_line_, "file ends after " + std::to_string(frame) + " of " +
                           std::to_string(bvh.frame_count) + " frames (truncated?)");
  }

  const std::string& source_;
  std::vector<Token> tokens_;
  size_t pos_ = 0;
  int last_line_ = 1;
};

}  // namespace

const char* bvh_channel_name(BvhChannel c) {
  static const char* names[] = {"Xposition", "Yposition", "Zposition",
                                "Xrotation", "Yrotation", "Zrotation"};
  return names[static_cast<int>(c)];
}

int Bvh::find(const std::string& name) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

Bvh parse_bvh(const std::string& text, const std::string& source) {
  return Parser(text, source).parse();
}

Bvh load_bvh_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw input_error(path, 0, "cannot open BVH file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_bvh(ss.str(), path);
}

}  // namespace kinedyn

#include "core/common/json_util.hpp"

#include <algorithm>

namespace kinedyn::json_util {

Json parse(const std::string& text, const std::string& source) {
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    const auto upto = std::min<size_t>(e.byte, text.size());
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + upto, '\n'));
    std::string what = e.what();
    // nlohmann prefixes "[json.exception.parse_error.101] parse error at line L, column C: ".
    const auto colon = what.find(": ", what.find("parse error"));
    throw input_error(
        source, line,
        "invalid JSON: " + (colon == std::string::npos ? what : what.substr(colon + 2)));
  } catch (const Json::out_of_range& e) {
    // A number beyond double ("1e400"): "[json.exception.out_of_range.406] number overflow
    // parsing '1e400'".  No byte offset is given; the line is that of the number's first use.
    std::string what = e.what();
    const auto bracket = what.find("] ");
    if (bracket != std::string::npos) what = what.substr(bracket + 2);
    int line = 0;
    if (const auto q = what.find('\''); q != std::string::npos) {
      const std::string token = what.substr(q + 1, what.rfind('\'') - q - 1);
      if (const auto at = text.find(token); !token.empty() && at != std::string::npos)
        line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
    }
    throw input_error(source, line, "invalid JSON: " + what);
  } catch (const Json::exception& e) {
    throw input_error(source, 0, std::string("invalid JSON: ") + e.what());
  }
}

const Json& Reader::member(const Json& obj, const std::string& key, const std::string& path) const {
  if (!obj.is_object()) fail(path, "expected an object");
  auto it = obj.find(key);
  if (it == obj.end()) fail(path, "missing field '" + key + "'");
  return *it;
}

double Reader::number(const Json& obj, const std::string& key, const std::string& path) const {
  const Json& v = member(obj, key, path);
  if (!v.is_number()) fail(path + "." + key, "expected a number");
  const double x = v.get<double>();
  if (!is_finite(x)) fail(path + "." + key, "not a finite number");
  return x;
}

double Reader::number_or(const Json& obj, const std::string& key, double fallback,
                         const std::string& path) const {
  if (!obj.is_object() || !obj.contains(key)) return fallback;
  return number(obj, key, path);
}

std::string Reader::string(const Json& obj, const std::string& key, const std::string& path) const {
  const Json& v = member(obj, key, path);
  if (!v.is_string()) fail(path + "." + key, "expected a string");
  return v.get<std::string>();
}

Vec3 Reader::vec3(const Json& obj, const std::string& key, const std::string& path) const {
  const Json& v = member(obj, key, path);
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
    fail(path + "." + key, "expected 3 numbers");
  const Vec3 out(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  if (!is_finite(out)) fail(path + "." + key, "not finite");
  return out;
}

glm::dvec2 Reader::vec2(const Json& obj, const std::string& key, const std::string& path) const {
  const Json& v = member(obj, key, path);
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
    fail(path + "." + key, "expected 2 numbers");
  const glm::dvec2 out(v[0].get<double>(), v[1].get<double>());
  if (!is_finite(out.x) || !is_finite(out.y)) fail(path + "." + key, "not finite");
  return out;
}

}  // namespace kinedyn::json_util

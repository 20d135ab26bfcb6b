#pragma once
// What every fuzz target shares (fuzz/README.md): the input as text, and the rule that bad
// input is a kinedyn::Error and nothing else.  Any other exception escapes the target, and
// libFuzzer reports it as a crash ("deadly signal" after std::terminate), with the input saved.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/common/error.hpp"

namespace kinedyn::fuzz {

inline std::string text_of(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// Runs `parse`; a kinedyn::Error is the expected answer to bad input and must say something.
template <class F>
void expect_clean(F&& parse) {
  try {
    parse();
  } catch (const Error& e) {
    if (e.what()[0] == '\0') {
      std::fprintf(stderr, "kinedyn::Error with an empty message\n");
      std::abort();
    }
  }
}

/// A parser's output must be finite: NaN or Inf from accepted input is a bug.
inline void require_finite(double x, const char* what) {
  if (!std::isfinite(x)) {
    std::fprintf(stderr, "non-finite %s accepted: %g\n", what, x);
    std::abort();
  }
}

}  // namespace kinedyn::fuzz

#pragma once
// Where the shipped data (models, actions, clips, retarget maps) lives.
#include <string>

namespace kinedyn {

/// The data directory: $KINEDYN_DATA when set, else the checkout's data/ as configured.
std::string data_dir();

/// The checkout's root directory, fixed when CMake configured the build (tests, benchmarks).
std::string source_dir();

/// The two configured paths themselves.  They live in one generated source file
/// (data_dir_config.cpp.in) rather than in a compile definition: a definition holding an
/// absolute path would make every translation unit's flags depend on where the tree is checked
/// out, and ccache would miss across clones and worktrees.
const char* configured_data_dir();
const char* configured_source_dir();

}  // namespace kinedyn

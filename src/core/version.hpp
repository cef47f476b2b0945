#pragma once
// Version and provenance of this build.
namespace ddem {
/// Semantic version of the project (CMake's PROJECT_VERSION).
const char* version();
/// `git describe --always --dirty` of the source tree at build time, or "unknown".
const char* git_revision();
}  // namespace ddem

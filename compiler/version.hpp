#pragma once
// The hjc version, from the CMake project version.

namespace hjc {
/// "MAJOR.MINOR.PATCH" of this build.
const char* version_string() noexcept;
}  // namespace hjc

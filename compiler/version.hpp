#pragma once
// The hjc version, from the CMake project version, and the commit it was
// built from (cmake/HjcVersion.cmake).

namespace hjc {
/// "MAJOR.MINOR.PATCH" of this build.
const char* version_string() noexcept;
/// The git commit of the sources built: 12 hex digits, "-dirty" appended
/// when tracked files differed from it, or "unknown" outside a git checkout.
const char* version_commit() noexcept;
}  // namespace hjc

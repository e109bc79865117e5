// AtomicTextFile (atomic_file.hpp): a temporary file beside the target,
// noted for the signal handlers, renamed over the target at the end.
#include "runtime/io/atomic_file.hpp"

#include "runtime/io/file_size_limit.hpp"
#include "runtime/io/output_target.hpp"
#include "runtime/io/pending_files.hpp"

#include <fmt/core.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace hjc::rt {

AtomicTextFile::AtomicTextFile(const std::string& path) : path_(path) {
  namespace fs = std::filesystem;
  target_ = fs::path(output_target(path, /*force=*/true));  // never a device or a folder; through a link
  if (target_.filename().empty()) throw std::runtime_error(fmt::format("{}: not a file name", path));
  fs::path dir = target_.parent_path();
  if (dir.empty()) dir = ".";
  tmp_ = temporary_name(target_);
  file_ = std::fopen(tmp_.c_str(), "wbx");
  if (!file_)
    throw std::runtime_error(fmt::format("{}: cannot write in {}: {}", path, dir.string(), std::strerror(errno)));
  register_pending_file(tmp_.string());  // a signal removes it (remove_pending_files)
}

AtomicTextFile::~AtomicTextFile() { discard(); }

void AtomicTextFile::discard() noexcept {
  if (file_) std::fclose(file_);
  file_ = nullptr;
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
  unregister_pending_file(tmp_.string());
}

void AtomicTextFile::append(std::string_view text) {
  if (!file_) throw std::logic_error(fmt::format("{}: written after it was committed or failed", path_));
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) {
    const int err = errno;
    discard();
    throw std::runtime_error(fmt::format("{}: cannot write: {}", path_, write_error_reason(err)));
  }
}

void AtomicTextFile::commit() {
  if (!file_) throw std::logic_error(fmt::format("{}: committed twice, or after a failed write", path_));
  bool ok = std::fflush(file_) == 0;
  int err = ok ? 0 : errno;
  std::FILE* f = file_;
  file_ = nullptr;
  if (std::fclose(f) != 0 && ok) ok = false, err = errno;
  if (!ok) {
    discard();
    throw std::runtime_error(fmt::format("{}: cannot write: {}", path_, write_error_reason(err)));
  }
  std::error_code ec;
  std::filesystem::rename(tmp_, target_, ec);
  if (ec) {
    discard();
    throw std::runtime_error(fmt::format("{}: cannot move the finished file into place: {}", path_, ec.message()));
  }
  committed_ = true;
  unregister_pending_file(tmp_.string());
}

}  // namespace hjc::rt

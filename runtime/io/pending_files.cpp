// The pending temporary files (pending_files.hpp): fixed slots, each a
// name and a state that a handler reads without locks.
#include "runtime/io/pending_files.hpp"

#include <fmt/core.h>

#include <atomic>
#include <cstring>
#include <unistd.h>

namespace hjc::rt {

namespace {

constexpr std::size_t kPathBytes = 4096;
enum State : int { kFree = 0, kFilling = 1, kNoted = 2 };

struct Slot {
  std::atomic<int> state{kFree};
  char path[kPathBytes]{};
};

Slot g_slots[kMaxPendingFiles];

static_assert(std::atomic<int>::is_always_lock_free, "a signal handler reads the slots' states");

std::atomic<unsigned long> g_temporary_names{0};

}  // namespace

std::filesystem::path temporary_name(const std::filesystem::path& target) {
  std::filesystem::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  return dir / fmt::format(".{}.tmp-{}-{}", target.filename().string(), ::getpid(), g_temporary_names.fetch_add(1));
}

void register_pending_file(const std::string& path) noexcept {
  if (path.empty() || path.size() >= kPathBytes) return;
  for (Slot& s : g_slots) {
    int expected = kFree;
    if (!s.state.compare_exchange_strong(expected, kFilling)) continue;
    std::memcpy(s.path, path.c_str(), path.size() + 1);
    s.state.store(kNoted);
    return;
  }
}

void unregister_pending_file(const std::string& path) noexcept {
  for (Slot& s : g_slots) {
    int expected = kNoted;
    if (s.state.load() != kNoted || std::strcmp(s.path, path.c_str()) != 0) continue;
    if (s.state.compare_exchange_strong(expected, kFilling)) {
      s.path[0] = '\0';
      s.state.store(kFree);
    }
    return;
  }
}

void remove_pending_files() noexcept {
  for (Slot& s : g_slots)
    if (s.state.load() == kNoted) ::unlink(s.path);
}

}  // namespace hjc::rt

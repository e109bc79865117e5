#pragma once
// Byte sizes as users write them ("512M", "8G", "1.5GiB") and as hjc prints
// them, and the memory this machine has.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace hjc::rt {

/// Parses "123", "512K", "512M", "8G", "1T" (also "KB"/"KiB"/"MiB"/..., any
/// case; fractions allowed: "1.5G"). Binary multiples (1K = 1024). Returns
/// nullopt for anything else, negative numbers and overflow.
std::optional<std::uint64_t> parse_byte_size(std::string_view text);

/// "1.50 GiB", "512.00 MiB", "900 B".
std::string format_bytes(std::uint64_t bytes);

/// Physical memory of this machine in bytes (0 when unknown).
std::uint64_t physical_memory_bytes();

}  // namespace hjc::rt

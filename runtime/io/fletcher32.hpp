#pragma once
// HDF5's Fletcher-32 checksum (the H5Z_FILTER_FLETCHER32 filter), for the
// chunks the value-file writer hands to H5Dwrite_chunk already filtered:
// HDF5's own filter never sees them, so the writer appends what it would.
// The sums run over the bytes as big-endian 16-bit words (an odd last byte
// as the high byte of a word), folded to 16 bits every 360 words; the
// filter appends sum2 << 16 | sum1 in little-endian byte order, and HDF5
// verifies it on every read (H5Dread fails on a chunk whose bytes changed).

#include <cstddef>
#include <cstdint>

namespace hjc::rt {

std::uint32_t fletcher32(const unsigned char* data, std::size_t bytes);

/// Writes fletcher32(data, bytes) after the data, as the filter stores it
/// (`data` has room for bytes + 4).
void append_fletcher32(unsigned char* data, std::size_t bytes);

}  // namespace hjc::rt

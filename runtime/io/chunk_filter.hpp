#pragma once
// Shuffle + deflate of value arrays, a chunk at a time, on threads.
//
// A chunk of `count` doubles (stored as float64 or float32), padded with
// zeros to `padded` values, becomes the bytes that HDF5's standard shuffle
// filter followed by its deflate filter store for it: the byte planes
// (byte b of value i at b * padded + i, little-endian) in one zlib stream
// (RFC 1950) that any inflate reads. Nothing here knows HDF5: the writer of
// value files (value_file_write.cpp) hands the bytes to H5Dwrite_chunk, so
// the filtering runs on the pool's threads instead of HDF5's one.
//
// The bytes depend only on the values, `padded` and the precision, never on
// the thread count.

#include "runtime/parallel.hpp"

#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <stdexcept>

namespace hjc::rt {

/// The deflate level of the streams: what the file's deflate filter records
/// (H5Pset_deflate). The streams use zlib's run-length strategy (chunk_filter.cpp).
inline constexpr int kDeflateLevel = 1;

/// A byte buffer that grows without zero-filling (the bytes are all written
/// before they are read); its capacity is kept from one chunk to the next.
struct ChunkBytes {
  std::unique_ptr<unsigned char[]> data;
  std::size_t size = 0, capacity = 0;
  void resize(std::size_t n) {
    if (n > capacity) {
      data.reset(new unsigned char[n]);
      capacity = n;
    }
    size = n;
  }
};

/// zlib could not start or failed; what() says how.
class ChunkFilterError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One chunk: `count` values from `values`, padded with zeros to `padded`
/// (>= count), stored as float (`single`) or double; the byte planes whose
/// bits are set in `stored_planes` (bit b: plane b) are stored, never
/// deflated (a plane known not to pay), the others as filtered_chunk decides.
struct ChunkSource {
  const double* values = nullptr;
  std::size_t count = 0;
  std::size_t padded = 0;
  bool single = false;
  unsigned stored_planes = 0;
};

/// Shuffle then deflate of one chunk, its values stored as float (`single`)
/// or double, the planes of `stored_planes` stored; the result replaces
/// `out`. Throws ChunkFilterError when zlib fails.
void filtered_chunk(const double* src, std::size_t count, std::size_t padded, bool single, ChunkBytes& out,
                    unsigned stored_planes = 0);

/// Filters `chunks` on `pool`, in batches of `per_thread` chunks a thread
/// (the filtered bytes in flight stay small), and hands each chunk's bytes
/// to `sink(index, bytes)` on the calling thread, in index order, a batch
/// once it is all filtered. Throws ChunkFilterError (what(): zlib's or the
/// allocator's message) when a chunk of a batch fails, before that batch
/// reaches the sink; what `sink` throws goes through unchanged. The bytes
/// and their order do not depend on the batches, only the time does.
void filter_chunks(std::span<const ChunkSource> chunks, ThreadPool& pool,
                   const std::function<void(std::size_t index, const ChunkBytes& bytes)>& sink,
                   std::size_t per_thread = 2);

}  // namespace hjc::rt

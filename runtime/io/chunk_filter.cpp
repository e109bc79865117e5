#include "runtime/io/chunk_filter.hpp"

#include <zlib.h>

#include <fmt/core.h>

#include <algorithm>
#include <bit>
#include <exception>
#include <mutex>
#include <string>
#include <vector>

namespace hjc::rt {

namespace {

// zlib level 1 with run-length matching only (Z_RLE): a standard deflate
// stream (any inflate reads it) at about twice the speed of level 1's
// default strategy, for a file 1% (Air3D) to 35% (the drone at 121^2, which
// has long equal runs) larger on the example value functions. Byte planes
// whose sample does not shrink are stored (deflate's stored blocks, in the
// same stream): on the drone at 201^2 the file is 8% larger (83% of the raw
// doubles instead of 76%) and `hjc compile` 70 ms (8.5%) cheaper in CPU.
constexpr int kDeflateStrategy = Z_RLE;

/// Whether deflating a byte plane pays: a sample of its first 4 KiB must
/// shrink to 80% or less (the low mantissa bytes of doubles shrink to about
/// 90%, at the full cost of deflate; the exponent bytes to a few percent).
bool plane_deflates(const unsigned char* plane, std::size_t n) {
  constexpr std::size_t kSample = 4096;
  const std::size_t m = std::min(n, kSample);
  if (m < 64) return true;
  struct Stream {  // one per thread, reset per sample
    z_stream zs{};
    bool ready = false;
    Stream() { ready = deflateInit2(&zs, kDeflateLevel, Z_DEFLATED, 15, 8, kDeflateStrategy) == Z_OK; }
    ~Stream() {
      if (ready) deflateEnd(&zs);
    }
  };
  thread_local Stream stream;
  if (!stream.ready) return true;
  z_stream& zs = stream.zs;
  deflateReset(&zs);
  unsigned char sample_out[kSample + 256];
  zs.next_in = const_cast<unsigned char*>(plane);
  zs.avail_in = static_cast<uInt>(m);
  zs.next_out = sample_out;
  zs.avail_out = static_cast<uInt>(sizeof sample_out);
  if (deflate(&zs, Z_FINISH) != Z_STREAM_END) return false;  // did not even fit: incompressible
  return zs.total_out * 5 <= m * 4;
}

/// HDF5's shuffle of `count` elements of `elem` bytes from `bytes` into
/// `shuffled` (elem planes of `padded` bytes, the padding zero).
void shuffle(const unsigned char* bytes, std::size_t count, std::size_t padded, std::size_t elem,
             ChunkBytes& shuffled) {
  // byte b of element i goes to b * padded + i (the file types are little-endian, as x86 and ARM are)
  static_assert(std::endian::native == std::endian::little, "the shuffle below writes little-endian bytes");
  shuffled.resize(padded * elem);
  constexpr std::size_t block = 4096;  // elements: a block of the source stays in L1 for all byte planes
  for (std::size_t i0 = 0; i0 < count; i0 += block) {
    const std::size_t i1 = std::min(count, i0 + block);
    for (std::size_t b = 0; b < elem; ++b) {
      unsigned char* plane = shuffled.data.get() + b * padded;
      for (std::size_t i = i0; i < i1; ++i) plane[i] = bytes[i * elem + b];
    }
  }
  for (std::size_t b = 0; b < elem; ++b)
    std::fill(shuffled.data.get() + b * padded + count, shuffled.data.get() + (b + 1) * padded,
              static_cast<unsigned char>(0));
}

/// Deflate of the `elem` byte planes of `shuffled` (each `padded` bytes, the
/// first `count` the values) into `out`, in one stream, the planes of
/// `stored_planes` stored.
void deflate_planes(ChunkBytes& shuffled, std::size_t count, std::size_t padded, std::size_t elem,
                    unsigned stored_planes, ChunkBytes& out) {
  // One deflate stream; each byte plane is either deflated or stored, by a
  // sample of it (plane_deflates): the low mantissa bytes of doubles are
  // close to random, and deflating them was most of the time for a few
  // percent of the file.
  const std::size_t plane_bytes = padded;
  z_stream zs{};
  if (deflateInit2(&zs, kDeflateLevel, Z_DEFLATED, 15, 8, kDeflateStrategy) != Z_OK)
    throw ChunkFilterError("zlib could not start (out of memory?)");
  // deflateBound covers a stream of stored blocks too (5 bytes per 64 KiB) and
  // the block ends that switching levels adds; the margin is for the latter.
  out.resize(deflateBound(&zs, static_cast<uLong>(shuffled.size)) + 64 * elem + 1024);
  zs.next_out = out.data.get();
  zs.avail_out = static_cast<uInt>(out.size);
  int level = kDeflateLevel, rc = Z_OK;
  // the parts of the stream: each plane's values, then its zero padding (deflated)
  auto feed = [&](unsigned char* begin, std::size_t n, int want, bool last) {
    if (rc != Z_OK || (n == 0 && !last)) return;
    if (want != level) {
      if (deflateParams(&zs, want, kDeflateStrategy) != Z_OK) {
        rc = Z_BUF_ERROR;
        return;
      }
      level = want;
    }
    zs.next_in = begin;
    zs.avail_in = static_cast<uInt>(n);
    rc = deflate(&zs, last ? Z_FINISH : Z_NO_FLUSH);
    if (!last && rc == Z_OK && zs.avail_in != 0) rc = Z_BUF_ERROR;
  };
  for (std::size_t b = 0; b < elem; ++b) {
    unsigned char* plane = shuffled.data.get() + b * plane_bytes;
    const bool last = b + 1 == elem;
    const bool deflated = (stored_planes >> b & 1u) == 0 && plane_deflates(plane, count);
    feed(plane, count, deflated ? kDeflateLevel : 0, last && padded == count);
    feed(plane + count, padded - count, kDeflateLevel, last && padded != count);
  }
  out.resize(zs.total_out);
  deflateEnd(&zs);
  if (rc != Z_STREAM_END) throw ChunkFilterError(fmt::format("zlib deflate failed ({})", rc));
}

}  // namespace

void filtered_chunk(const double* src, std::size_t count, std::size_t padded, bool single, ChunkBytes& out,
                    unsigned stored_planes) {
  thread_local std::vector<float> floats;
  thread_local ChunkBytes shuffled;
  const std::size_t elem = single ? sizeof(float) : sizeof(double);
  const unsigned char* bytes = reinterpret_cast<const unsigned char*>(src);
  if (single) {
    floats.resize(count);
    for (std::size_t i = 0; i < count; ++i) floats[i] = static_cast<float>(src[i]);
    bytes = reinterpret_cast<const unsigned char*>(floats.data());
  }
  shuffle(bytes, count, padded, elem, shuffled);
  deflate_planes(shuffled, count, padded, elem, stored_planes, out);
}

void filter_chunks(std::span<const ChunkSource> chunks, ThreadPool& pool,
                   const std::function<void(std::size_t index, const ChunkBytes& bytes)>& sink,
                   std::size_t per_thread) {
  const std::size_t batch = std::max<std::size_t>(1, per_thread) * pool.size();
  std::vector<ChunkBytes> done(batch);
  for (std::size_t first = 0; first < chunks.size(); first += batch) {
    const std::size_t count = std::min(batch, chunks.size() - first);
    std::mutex mu;
    std::string error;
    pool.run(count, [&](std::size_t i, std::size_t) {
      try {
        const ChunkSource& c = chunks[first + i];
        filtered_chunk(c.values, c.count, c.padded, c.single, done[i], c.stored_planes);
      } catch (const std::exception& e) {
        std::lock_guard lock(mu);
        error = e.what();
      }
    });
    if (!error.empty()) throw ChunkFilterError(error);
    for (std::size_t i = 0; i < count; ++i) sink(first + i, done[i]);
  }
}

}  // namespace hjc::rt

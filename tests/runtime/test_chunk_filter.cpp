// runtime/io/chunk_filter alone (no HDF5): shuffle + deflate of value
// chunks, inflated again with zlib's own inflate and unshuffled by a literal
// loop, must give back the values' bytes (float64, or their float32
// conversion) followed by zero padding; filter_chunks on 1 and 2 threads
// gives the same bytes as filtered_chunk, in index order, for chunks of
// either precision together and batches of any size.

#include "runtime/io/chunk_filter.hpp"
#include "runtime/parallel.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <stdexcept>
#include <vector>

using namespace hjc::rt;

namespace {

/// `n` doubles of random bits (every byte plane close to incompressible).
std::vector<double> random_doubles(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<double> v(n);
  for (auto& x : v) {
    const std::uint64_t bits = rng();
    std::memcpy(&x, &bits, sizeof x);
  }
  return v;
}

/// `n` smooth values with runs (the high byte planes deflate, the low ones not).
std::vector<double> smooth_doubles(std::size_t n) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = i % 300 < 100 ? 1.5 : std::sin(0.001 * static_cast<double>(i));
  return v;
}

/// zlib's inflate of a whole stream (RFC 1950, as HDF5's deflate filter reads it).
std::vector<unsigned char> inflate_all(const ChunkBytes& in, std::size_t expected) {
  std::vector<unsigned char> out(expected + 1);  // one more: a longer stream shows
  z_stream zs{};
  EXPECT_EQ(inflateInit(&zs), Z_OK);
  zs.next_in = in.data.get();
  zs.avail_in = static_cast<uInt>(in.size);
  zs.next_out = out.data();
  zs.avail_out = static_cast<uInt>(out.size());
  EXPECT_EQ(inflate(&zs, Z_FINISH), Z_STREAM_END);
  EXPECT_EQ(zs.avail_in, 0u) << "bytes after the end of the stream";
  out.resize(zs.total_out);
  inflateEnd(&zs);
  return out;
}

/// The literal twin of the filter, read backwards: inflate, then byte b of
/// element i from b * padded + i; checks the values' bytes and the zero padding.
void expect_round_trip(const std::vector<double>& src, std::size_t count, std::size_t padded, bool single,
                       const ChunkBytes& filtered) {
  const std::size_t elem = single ? sizeof(float) : sizeof(double);
  const auto planes = inflate_all(filtered, padded * elem);
  ASSERT_EQ(planes.size(), padded * elem);
  std::size_t bad = 0;
  for (std::size_t i = 0; i < padded; ++i) {
    unsigned char want[sizeof(double)] = {};
    if (i < count) {
      if (single) {
        const float f = static_cast<float>(src[i]);
        std::memcpy(want, &f, sizeof f);
      } else {
        std::memcpy(want, &src[i], sizeof(double));
      }
    }
    for (std::size_t b = 0; b < elem; ++b) bad += planes[b * padded + i] != want[b];
  }
  EXPECT_EQ(bad, 0u) << "count " << count << ", padded " << padded << ", single " << single;
}

bool same_bytes(const ChunkBytes& a, const ChunkBytes& b) {
  return a.size == b.size && (a.size == 0 || std::memcmp(a.data.get(), b.data.get(), a.size) == 0);
}

}  // namespace

TEST(ChunkFilter, OneChunkRoundTripsThroughInflate) {
  // below the 64-value sample floor, one plane under 64 KiB, planes of
  // several stored blocks (over 64 KiB), with and without padding
  const std::size_t counts[] = {1, 40, 1000, 5000, 100000};
  for (const bool single : {false, true})
    for (const std::size_t count : counts)
      for (const std::size_t pad : {std::size_t{0}, std::size_t{37}})
        for (const bool smooth : {false, true}) {
          const auto src = smooth ? smooth_doubles(count) : random_doubles(count, count + pad);
          ChunkBytes out;
          filtered_chunk(src.data(), count, count + pad, single, out);
          ASSERT_GT(out.size, 0u);
          expect_round_trip(src, count, count + pad, single, out);
        }
}

TEST(ChunkFilter, SmoothValuesShrinkRandomOnesStayNearTheirSize) {
  const std::size_t n = 100000;
  ChunkBytes smooth, random;
  filtered_chunk(smooth_doubles(n).data(), n, n, false, smooth);
  filtered_chunk(random_doubles(n, 7).data(), n, n, false, random);
  EXPECT_LT(smooth.size, n * sizeof(double) * 3 / 4);
  // stored planes: at most deflate's 5 bytes a 64 KiB block over the raw bytes
  EXPECT_LE(random.size, n * sizeof(double) + n * sizeof(double) / 1000 + 64);
}

TEST(ChunkFilter, ChunksOnOneAndTwoThreadsAreFilteredChunkInOrder) {
  // 11 chunks: several batches (two a thread) on either pool, the last one padded
  const std::size_t per = 3000, chunks = 11, last = 1234;
  const auto values = smooth_doubles(per * (chunks - 1) + last);
  auto noisy = random_doubles(values.size(), 3);
  for (std::size_t i = 0; i < noisy.size(); i += 2) noisy[i] = values[i];
  const std::vector<double>* const inputs[] = {&values, &noisy};
  for (const bool single : {false, true})
    for (const std::vector<double>* data : inputs) {
      std::vector<ChunkSource> sources;
      for (std::size_t c = 0; c < chunks; ++c)
        sources.push_back({data->data() + c * per, c + 1 < chunks ? per : last, per, single});
      std::vector<ChunkBytes> direct(chunks);
      for (std::size_t c = 0; c < chunks; ++c)
        filtered_chunk(sources[c].values, sources[c].count, sources[c].padded, single, direct[c]);
      for (const std::size_t threads : {1u, 2u}) {
        ThreadPool pool(threads);
        std::vector<std::size_t> order;
        std::vector<ChunkBytes> got(chunks);
        filter_chunks(sources, pool, [&](std::size_t i, const ChunkBytes& bytes) {
          order.push_back(i);
          got[i].resize(bytes.size);
          std::memcpy(got[i].data.get(), bytes.data.get(), bytes.size);
        });
        ASSERT_EQ(order.size(), chunks) << threads << " threads";
        for (std::size_t c = 0; c < chunks; ++c) {
          EXPECT_EQ(order[c], c) << threads << " threads";
          EXPECT_TRUE(same_bytes(got[c], direct[c])) << "chunk " << c << ", " << threads << " threads";
          expect_round_trip(std::vector<double>(sources[c].values, sources[c].values + sources[c].count),
                            sources[c].count, sources[c].padded, single, got[c]);
        }
      }
    }
}

TEST(ChunkFilter, APlaneMarkedStoredIsStoredAndStillRoundTrips) {
  // constant values: every plane deflates to a few bytes, unless marked stored
  const std::size_t n = 20000;
  const std::vector<double> ones(n, 0.75);
  for (const bool single : {false, true}) {
    const std::size_t elem = single ? sizeof(float) : sizeof(double);
    ChunkBytes deflated, one_stored, all_stored;
    filtered_chunk(ones.data(), n, n, single, deflated);
    filtered_chunk(ones.data(), n, n, single, one_stored, 1u << 2);
    filtered_chunk(ones.data(), n, n, single, all_stored, (1u << elem) - 1);
    EXPECT_LT(deflated.size, n / 20);
    // a stored plane costs its bytes (and deflate's 5 a 64 KiB block); the deflated ones almost nothing
    EXPECT_GE(one_stored.size, n);
    EXPECT_LT(one_stored.size, n + n / 20);
    EXPECT_GE(all_stored.size, n * elem);
    for (const ChunkBytes* c : {&deflated, &one_stored, &all_stored}) expect_round_trip(ones, n, n, single, *c);
  }
}

TEST(ChunkFilter, ChunksOfBothPrecisionsInAnyBatchesAreFilteredChunkInOrder) {
  // a snapshot's chunks and its error array's (float32, a plane stored) in one call, as the value-file writer
  // hands them over, in batches of 1, 2 and 4 a thread
  const auto values = smooth_doubles(9000);
  std::vector<ChunkSource> sources;
  for (std::size_t c = 0; c < 3; ++c) sources.push_back({values.data() + c * 3000, 3000, 3000, false, 0});
  for (std::size_t c = 0; c < 2; ++c)
    sources.push_back({values.data() + c * 5000, std::size_t{c ? 4000u : 5000u}, 5000, true, 4});
  std::vector<ChunkBytes> direct(sources.size());
  for (std::size_t c = 0; c < sources.size(); ++c)
    filtered_chunk(sources[c].values, sources[c].count, sources[c].padded, sources[c].single, direct[c],
                   sources[c].stored_planes);
  for (const std::size_t threads : {1u, 2u})
    for (const std::size_t per_thread : {1u, 2u, 4u}) {
      ThreadPool pool(threads);
      std::vector<std::size_t> order;
      filter_chunks(
          sources, pool,
          [&](std::size_t i, const ChunkBytes& bytes) {
            order.push_back(i);
            ChunkBytes got;
            got.resize(bytes.size);
            std::memcpy(got.data.get(), bytes.data.get(), bytes.size);
            EXPECT_TRUE(same_bytes(got, direct[i])) << "chunk " << i << ", " << threads << " threads";
          },
          per_thread);
      EXPECT_EQ(order, (std::vector<std::size_t>{0, 1, 2, 3, 4})) << threads << " threads, " << per_thread;
    }
}

TEST(ChunkFilter, WhatTheSinkThrowsGoesThrough) {
  const auto values = smooth_doubles(1000);
  const std::vector<ChunkSource> sources{{values.data(), 500, 500}, {values.data() + 500, 500, 500}};
  ThreadPool pool(2);
  std::size_t calls = 0;
  EXPECT_THROW(filter_chunks(sources, pool,
                             [&](std::size_t, const ChunkBytes&) {
                               ++calls;
                               throw std::logic_error("sink");
                             }),
               std::logic_error);
  EXPECT_EQ(calls, 1u);
  filter_chunks({}, pool, [&](std::size_t, const ChunkBytes&) { ++calls; });  // no chunks: no call
  EXPECT_EQ(calls, 1u);
}

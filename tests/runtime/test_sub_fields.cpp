// Tubes of some axes (Source::sub_field, sub_field.hpp): the layout read at
// nodes and over blocks against a literal twin; solves with
// such tubes against the same tubes as whole-grid fields, V bitwise the
// same (both precisions, 1 and 2 threads, the edge bounds lazy, stored and
// absorbing changing tubes, a min of sources, blocks across and inside the
// block plan's axes); folds of them (a min or max of sub fields, kept as
// their parts) likewise; the memory they cost; bad sub fields refused. A
// negative control shows each comparison can fail.

#include "bench/problems.hpp"
#include "runtime/blocks.hpp"
#include "runtime/edge_bounds.hpp"
#include "runtime/memory.hpp"
#include "runtime/solve_error.hpp"
#include "runtime/stage_solver.hpp"
#include "runtime/sub_field.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstring>
#include <random>

using namespace hjc::bench;
using namespace hjc::rt;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

namespace {

// ---- the layout, literally -------------------------------------------------

// The value at node f: `values` indexed row-major by f's indices along `axes`.
double literal_at(const Grid& g, const std::vector<int>& axes, const std::vector<double>& values, std::size_t f) {
  const MultiIndex i = g.multi(f);
  std::size_t s = 0;
  for (int k : axes) s = s * g.extent(k) + i[static_cast<std::size_t>(k)];
  return values[s];
}

std::vector<double> literal_whole(const Grid& g, const std::vector<int>& axes, const std::vector<double>& values) {
  std::vector<double> out(g.size());
  for (std::size_t f = 0; f < out.size(); ++f) out[f] = literal_at(g, axes, values, f);
  return out;
}

std::size_t count_of(const Grid& g, const std::vector<int>& axes) {
  std::size_t n = 1;
  for (int k : axes) n *= g.extent(k);
  return n;
}

TEST(SubFieldLayout, NodesAndBlocksReadTheLiteralValues) {
  std::mt19937 rng(7);
  std::size_t subsets = 0;
  for (int d = 2; d <= 5; ++d) {
    std::vector<Axis> ax;
    for (int k = 0; k < d; ++k)
      ax.push_back(Axis{"x" + std::to_string(k), -1, 1, 4 + static_cast<std::size_t>((k * 3 + d) % 3),
                        k == 1 && d > 2});
    const Grid g(ax);
    for (unsigned mask = 0; mask < (1u << d); ++mask) {
      std::vector<int> axes;
      for (int k = 0; k < d; ++k)
        if (mask & (1u << k)) axes.push_back(k);
      std::vector<double> values(count_of(g, axes));
      for (double& v : values) v = std::uniform_real_distribution<double>(-1, 1)(rng);
      const SubField f(g, axes, values);
      const std::vector<double> whole = literal_whole(g, axes, values);
      ASSERT_EQ(f.size(), values.size());
      for (std::size_t i = 0; i < g.size(); ++i) ASSERT_EQ(f.at(i), whole[i]) << d << " " << mask << " " << i;
      EXPECT_EQ(spread_whole(f, g.size()), whole);
      EXPECT_EQ(sub_values(g, axes, whole), values);
      std::vector<double> out(g.size());
      for (int trial = 0; trial < 20; ++trial) {
        const std::size_t off = std::uniform_int_distribution<std::size_t>(0, g.size() - 1)(rng);
        const std::size_t len = std::uniform_int_distribution<std::size_t>(0, g.size() - off)(rng);
        f.spread(off, len, out.data());
        for (std::size_t j = 0; j < len; ++j) ASSERT_EQ(out[j], whole[off + j]) << off << " " << j;
      }
      ++subsets;
    }
  }
  EXPECT_EQ(subsets, 4u + 8u + 16u + 32u);
}

TEST(SubFieldLayout, FoldsReadTheLiteralMinOrMaxOfTheirParts) {
  // random parts (some axes each, the same axes twice too) folded by min and
  // by max: at() and spread() against the literal left fold of the parts'
  // whole-grid values; the values include exact ties and signed zeros, where
  // the order of the fold decides the bits
  std::mt19937 rng(11);
  std::size_t folds = 0;
  for (int d = 2; d <= 5; ++d) {
    std::vector<Axis> ax;
    for (int k = 0; k < d; ++k)
      ax.push_back(Axis{"x" + std::to_string(k), -1, 1, 3 + static_cast<std::size_t>((k * 2 + d) % 3), false});
    const Grid g(ax);
    for (int trial = 0; trial < 12; ++trial) {
      const std::size_t count = std::uniform_int_distribution<std::size_t>(2, 5)(rng);
      const bool is_min = trial % 2 == 0;
      std::vector<std::vector<double>> values(count);
      std::vector<SubField> parts;
      std::vector<double> whole;
      for (std::size_t p = 0; p < count; ++p) {
        std::vector<int> axes;
        for (int k = 0; k < d; ++k)
          if (std::uniform_int_distribution<int>(0, 2)(rng) == 0) axes.push_back(k);
        if (axes.empty()) axes.push_back(std::uniform_int_distribution<int>(0, d - 1)(rng));
        values[p].resize(count_of(g, axes));
        for (double& v : values[p]) {
          const int pick = std::uniform_int_distribution<int>(0, 5)(rng);
          v = pick == 0   ? 0.0
              : pick == 1 ? -0.0
              : pick == 2 ? 0.25
                          : std::uniform_real_distribution<double>(-1, 1)(rng);
        }
        parts.emplace_back(g, axes, values[p]);
        const std::vector<double> w = literal_whole(g, axes, values[p]);
        if (p == 0) whole = w;
        else
          for (std::size_t i = 0; i < whole.size(); ++i)
            whole[i] = is_min ? std::min(whole[i], w[i]) : std::max(whole[i], w[i]);
      }
      const SubField f = SubField::fold(is_min, parts);
      ASSERT_EQ(f.parts(), count);
      std::size_t stored = 0;
      for (const auto& v : values) stored += v.size();
      EXPECT_EQ(f.size(), stored);
      for (std::size_t i = 0; i < g.size(); ++i) {
        const double a = f.at(i);
        ASSERT_EQ(std::memcmp(&a, &whole[i], sizeof a), 0) << d << " " << trial << " " << i;
      }
      EXPECT_TRUE(bitwise_equal(spread_whole(f, g.size()), whole));
      std::vector<double> out(g.size());
      for (int t = 0; t < 20; ++t) {
        const std::size_t off = std::uniform_int_distribution<std::size_t>(0, g.size() - 1)(rng);
        const std::size_t len = std::uniform_int_distribution<std::size_t>(0, g.size() - off)(rng);
        f.spread(off, len, out.data());
        EXPECT_TRUE(bitwise_equal(std::vector<double>(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(len)),
                                  std::vector<double>(whole.begin() + static_cast<std::ptrdiff_t>(off),
                                                      whole.begin() + static_cast<std::ptrdiff_t>(off + len))));
      }
      ++folds;
    }
  }
  EXPECT_EQ(folds, 48u);
  // a fold is of single fields of one grid, 1 to kMaxParts of them
  const Grid g({Axis{"x", 0, 1, 5, false}, Axis{"y", 0, 1, 6, false}});
  const std::vector<double> v(5, 0.0);
  const std::vector<int> x{0};
  const SubField one(g, x, v);
  EXPECT_THROW(SubField::fold(true, {}), std::invalid_argument);
  EXPECT_THROW(SubField::fold(true, std::vector<SubField>(SubField::kMaxParts + 1, one)), std::invalid_argument);
  const SubField two = SubField::fold(false, std::vector<SubField>{one, one});
  EXPECT_THROW(SubField::fold(true, std::vector<SubField>{one, two}), std::invalid_argument);
  const Grid other({Axis{"x", 0, 1, 5, false}, Axis{"y", 0, 1, 7, false}});
  EXPECT_THROW(SubField::fold(true, std::vector<SubField>{one, SubField(other, x, v)}), std::invalid_argument);
}

TEST(SubFieldLayout, AxesMustBeIncreasingAndTheValuesOnePerNodeOfThem) {
  const Grid g({Axis{"x", 0, 1, 5, false}, Axis{"y", 0, 1, 6, false}});
  const std::vector<double> v(5, 0.0);
  const std::vector<int> both{1, 0}, beyond{2}, x{0};
  EXPECT_THROW(SubField(g, both, std::vector<double>(30, 0.0)), std::invalid_argument);
  EXPECT_THROW(SubField(g, beyond, v), std::invalid_argument);
  EXPECT_THROW(SubField(g, x, std::vector<double>(6, 0.0)), std::invalid_argument);
  EXPECT_NO_THROW(SubField(g, x, v));
}

// ---- solves ----------------------------------------------------------------

// f(x) at the nodes of `axes`, as a sub field or spread over the grid
Source tube(const Grid& g, std::vector<int> axes, const std::function<double(std::span<const double>)>& f, bool sub,
            bool perturb = false) {
  std::vector<double> whole = sample(g, f);
  std::vector<double> values = sub_values(g, axes, whole);
  if (perturb) *std::max_element(values.begin(), values.end()) += 1e-6;  // the target's peak: where it binds
  if (sub) return Source::sub_field(std::move(axes), std::move(values));
  return Source::field(literal_whole(g, axes, values));
}

// A Dubins car (x, y, theta periodic) with a wind on x: r on (x, y), q on
// (y) or (x, y) or a time field, the terminal a constant or a field.
struct Car {
  Grid grid;
  std::shared_ptr<Dynamics> dyn;
};

Car car(std::size_t nx, std::size_t ny, std::size_t nth) {
  Car c{Grid({Axis{"x", -3, 3, nx, false}, Axis{"y", -2, 2, ny, false}, Axis{"theta", -M_PI, M_PI, nth, true}}), {}};
  c.dyn = std::make_shared<Dynamics>(Dynamics::zeros(3, 1, 1));
  std::vector<double> cs(c.grid.size()), sn(c.grid.size());
  for (std::size_t i = 0; i < cs.size(); ++i) {
    const double th = c.grid.coord(2, c.grid.multi(i)[2]);
    cs[i] = std::cos(th);
    sn[i] = std::sin(th);
  }
  c.dyn->f0[0] = Source::field(std::move(cs));
  c.dyn->f0[1] = Source::field(std::move(sn));
  c.dyn->g(2, 0) = Source::constant(1.0);
  c.dyn->dcoef(0, 0) = Source::constant(1.0);
  c.dyn->U.factors = {SetFactor::box(0, {-1.5}, {1.5})};
  c.dyn->Dset.factors = {SetFactor::box(0, {-0.2}, {0.2})};
  return c;
}

enum class Edges { lazy, stored, absorbing };

// The min or max of tubes of some axes: as a fold of sub fields (Source::
// min_of / max_of of them, kept as its parts), or as the whole-grid field of
// the literal fold, node by node in the operands' order.
using Operand = std::pair<std::vector<int>, double (*)(std::span<const double>)>;  // its axes, its function

Source fold_tube(const Grid& g, bool is_min, const std::vector<Operand>& ops, bool sub, bool perturb = false) {
  std::vector<Source> parts;
  std::vector<double> whole;
  for (std::size_t k = 0; k < ops.size(); ++k) {
    Source p = tube(g, ops[k].first, ops[k].second, true, perturb && k == 0);
    const std::vector<double> w = literal_whole(g, p.axes, *p.data);
    if (k == 0) whole = w;
    else
      for (std::size_t i = 0; i < w.size(); ++i)
        whole[i] = is_min ? std::min(whole[i], w[i]) : std::max(whole[i], w[i]);
    parts.push_back(std::move(p));
  }
  if (!sub) return Source::field(std::move(whole));
  return is_min ? Source::min_of(std::move(parts)) : Source::max_of(std::move(parts));
}

std::vector<double> solve_car(const Car& c, bool sub, Edges edges, const SolverSettings& s, bool perturb = false,
                              bool fold = false) {
  const Grid& g = c.grid;
  Source r = tube(
      g, {0, 1}, [](auto x) { return 0.6 - std::hypot(x[0] - 1.5, x[1]); }, sub, perturb);
  Source q = tube(g, {1}, [](auto x) { return 1.7 - std::abs(x[1]); }, sub);
  if (fold) {  // r: either of two strips, one of x and one of y; q: a min of a tube of y and one of x
    r = fold_tube(g, false,
                  {{{0}, [](std::span<const double> x) { return 0.4 - std::abs(x[0] - 1.5); }},
                   {{1}, [](std::span<const double> x) { return 0.3 - std::abs(x[1] + 1.0); }}},
                  sub, perturb);
    q = fold_tube(g, true,
                  {{{1}, [](std::span<const double> x) { return 1.7 - std::abs(x[1]); }},
                   {{0}, [](std::span<const double> x) { return 2.8 - std::abs(x[0]); }}},
                  sub);
  }
  Source l = Source::constant(-kInf);
  if (edges == Edges::stored)  // a terminal of x and y (spread whole when it is a sub field)
    l = tube(g, {0, 1}, [](auto x) { return -std::hypot(x[0], x[1]); }, sub);
  if (edges == Edges::absorbing)  // a constraint that changes in time beside the fixed one: min of the two
    q = Source::min_of({q, Source::time_field([&g](double t, std::span<double> out) {
                          for (std::size_t i = 0; i < out.size(); ++i)
                            out[i] = 2.6 - std::abs(g.coord(0, g.multi(i)[0])) + 0.1 * t;
                        })});
  Stage st{"reach", 0, 0.7, c.dyn, r, q, l, {0.35}};
  const GroupResult res = solve_stage(g, st, s);
  std::vector<double> all = res.stages[0].value_t0;
  for (const Snapshot& sn : res.stages[0].outputs) all.insert(all.end(), sn.values.begin(), sn.values.end());
  return all;
}

struct Case {
  Precision precision;
  int threads;
  Edges edges;
};

class SubFields : public ::testing::TestWithParam<Case> {};

TEST_P(SubFields, SolveAsTheWholeGridFieldsDo) {
  const Case c = GetParam();
  SolverSettings s;
  s.precision = c.precision;
  s.threads = c.threads;
  const Car problem = car(25, 21, 16);
  const auto whole = solve_car(problem, false, c.edges, s);
  const auto sub = solve_car(problem, true, c.edges, s);
  EXPECT_TRUE(bitwise_equal(whole, sub));
  // negative control: one value of r a little off changes V
  EXPECT_FALSE(bitwise_equal(whole, solve_car(problem, true, c.edges, s, /*perturb=*/true)));
}

// Folds of sub fields (min_of / max_of of them, SubField::fold): the same
// solves, r and q each a fold of two, against the whole-grid fields of the
// literal folds.
TEST_P(SubFields, FoldsSolveAsTheWholeGridFieldsDo) {
  const Case c = GetParam();
  SolverSettings s;
  s.precision = c.precision;
  s.threads = c.threads;
  const Car problem = car(25, 21, 16);
  const auto whole = solve_car(problem, false, c.edges, s, false, true);
  const auto fold = solve_car(problem, true, c.edges, s, false, true);
  EXPECT_TRUE(bitwise_equal(whole, fold));
  EXPECT_FALSE(bitwise_equal(whole, solve_car(problem, true, c.edges, s, /*perturb=*/true, true)));
}

INSTANTIATE_TEST_SUITE_P(All, SubFields,
                         ::testing::Values(Case{Precision::float64, 1, Edges::lazy},
                                           Case{Precision::float64, 2, Edges::stored},
                                           Case{Precision::float64, 2, Edges::absorbing},
                                           Case{Precision::float32, 2, Edges::lazy},
                                           Case{Precision::float32, 1, Edges::absorbing}));

TEST(SubFieldsBlocks, TubesOfAxesAcrossAndInsideTheBlocks) {
  // 4-D, m = 1: axes 0 and 1 across the blocks, 2 and 3 inside them; r on
  // (0, 3), q on (1, 2); the edge bounds lazy
  const Grid g({Axis{"a", -2, 2, 9, false}, Axis{"b", -2, 2, 8, false}, Axis{"c", -2, 2, 60, false},
                Axis{"d", -2, 2, 60, false}});
  ASSERT_EQ(BlockPlan(g).m, 1);
  auto dyn = std::make_shared<Dynamics>(Dynamics::zeros(4, 4, 0));
  for (int k = 0; k < 4; ++k) dyn->g(static_cast<std::size_t>(k), static_cast<std::size_t>(k)) = Source::constant(1.0);
  dyn->U.factors = {SetFactor::ball(0, {0, 0, 0, 0}, 1.0)};
  auto solve = [&](bool sub) {
    const Source r = tube(g, {0, 3}, [](auto x) { return 0.5 - std::hypot(x[0] - 1, x[3] + 0.5); }, sub);
    const Source q = tube(g, {1, 2}, [](auto x) { return 1.5 - std::max(std::abs(x[1]), std::abs(x[2] - 0.3)); }, sub);
    Stage st{"reach", 0, 0.3, dyn, r, q, Source::constant(-kInf), {}};
    SolverSettings s;
    s.threads = 2;
    return solve_stage(g, st, s).stages[0].value_t0;
  };
  EXPECT_TRUE(bitwise_equal(solve(false), solve(true)));
}

TEST(SubFieldsBlocks, FoldsOfAxesAcrossAndInsideTheBlocks) {
  // as above, r the max of tubes of (0) and (3), q the min of (1, 2) and (2);
  // the edge bounds lazy, so the ceilings fold the faces' rows part by part
  const Grid g({Axis{"a", -2, 2, 9, false}, Axis{"b", -2, 2, 8, false}, Axis{"c", -2, 2, 60, false},
                Axis{"d", -2, 2, 60, false}});
  auto dyn = std::make_shared<Dynamics>(Dynamics::zeros(4, 4, 0));
  for (int k = 0; k < 4; ++k) dyn->g(static_cast<std::size_t>(k), static_cast<std::size_t>(k)) = Source::constant(1.0);
  dyn->U.factors = {SetFactor::ball(0, {0, 0, 0, 0}, 1.0)};
  auto solve = [&](bool sub, bool perturb) {
    const Source r = fold_tube(g, false,
                               {{{0}, [](std::span<const double> x) { return 0.5 - std::abs(x[0] - 1); }},
                                {{3}, [](std::span<const double> x) { return 0.4 - std::abs(x[3] + 0.5); }}},
                               sub, perturb);
    const Source q = fold_tube(g, true,
                               {{{1, 2}, [](std::span<const double> x) { return 1.5 - std::abs(x[1]) - 0.1 * x[2]; }},
                                {{2}, [](std::span<const double> x) { return 1.8 - std::abs(x[2] - 0.3); }}},
                               sub);
    Stage st{"reach", 0, 0.3, dyn, r, q, Source::constant(-kInf), {}};
    SolverSettings s;
    s.threads = 2;
    return solve_stage(g, st, s).stages[0].value_t0;
  };
  const auto whole = solve(false, false);
  EXPECT_TRUE(bitwise_equal(whole, solve(true, false)));
  EXPECT_FALSE(bitwise_equal(whole, solve(true, true)));
}

TEST(SubFieldsMemory, ATubeOfSomeAxesCostsItsValuesNotAnArrayOfTheGrid) {
  const Car c = car(25, 21, 16);
  auto stage = [&](bool sub) {
    return Stage{"reach", 0, 0.7, c.dyn, tube(c.grid, {0, 1}, [](auto x) { return x[0]; }, sub),
                 tube(c.grid, {1}, [](auto x) { return x[1]; }, sub), Source::constant(-kInf), {}};
  };
  SolverSettings s;
  s.threads = 1;
  const Stage whole = stage(false), sub = stage(true);
  const MemoryBreakdown a = memory_breakdown(c.grid, std::span<const Stage>(&whole, 1), s);
  const MemoryBreakdown b = memory_breakdown(c.grid, std::span<const Stage>(&sub, 1), s);
  // the dynamics' two fields, then the tubes: two arrays of the grid, or 25 x 21 + 21 values
  EXPECT_EQ(a.fields, 4 * c.grid.size() * sizeof(double));
  EXPECT_EQ(b.fields, (2 * c.grid.size() + 25 * 21 + 21) * sizeof(double));
  EXPECT_GT(b.scratch, a.scratch);  // each thread spreads two blocks of them
}

TEST(SubFieldsMemory, AFoldCostsItsPartsValuesAndTooManyPartsAnArray) {
  const Car c = car(25, 21, 16);
  SolverSettings s;
  s.threads = 1;
  auto fields = [&](Source r) {
    const Stage st{"reach", 0, 0.7, c.dyn, std::move(r), Source::constant(1.0), Source::constant(-kInf), {}};
    return memory_breakdown(c.grid, std::span<const Stage>(&st, 1), s).fields;
  };
  auto part = [&](std::vector<int> axes) { return tube(c.grid, axes, [](auto x) { return x[0] - x[1]; }, true); };
  const std::uint64_t dynamics = 2 * c.grid.size() * sizeof(double);
  EXPECT_EQ(fields(Source::max_of({part({0}), part({1})})), dynamics + (25 + 21) * sizeof(double));
  // more parts than a fold holds: an array of the grid, as any other min or max
  std::vector<Source> many(SubField::kMaxParts + 1, part({0}));
  EXPECT_EQ(fields(Source::max_of(many)), dynamics + c.grid.size() * sizeof(double) +
                                              (SubField::kMaxParts + 1) * 25 * sizeof(double));
}

TEST(SubFieldsErrors, WrongSizesAxesAndNaNAreRefusedByName) {
  const Car c = car(9, 7, 8);
  auto solve_with = [&](Source target) {
    Stage st{"s", 0, 0.1, c.dyn, std::move(target), Source::constant(1.0), Source::constant(-kInf), {}};
    return solve_stage(c.grid, st);
  };
  EXPECT_THAT([&] { solve_with(Source::sub_field({0, 1}, std::vector<double>(62, 0.0))); },
              ThrowsMessage<SolveError>(HasSubstr("target r has 62 values, its axes 63 nodes")));
  EXPECT_THAT([&] { solve_with(Source::sub_field({1, 0}, std::vector<double>(63, 0.0))); },
              ThrowsMessage<SolveError>(HasSubstr("target r varies along axes that are not increasing axes")));
  EXPECT_THAT([&] { solve_with(Source::sub_field({3}, std::vector<double>(4, 0.0))); },
              ThrowsMessage<SolveError>(HasSubstr("not increasing axes of the grid's 3")));
  std::vector<double> bad(7, 1.0);
  bad[2] = std::nan("");
  EXPECT_THAT([&] { solve_with(Source::sub_field({1}, bad)); },
              ThrowsMessage<SolveError>(HasSubstr("target r is nan at node 16 (x=-3, y=-0.666667")));
  EXPECT_THAT([&] { solve_with(Source::max_of({Source::sub_field({0}, std::vector<double>(9, 0.0)),
                                               Source::sub_field({1}, bad)})); },
              ThrowsMessage<SolveError>(HasSubstr("target r operand 1 is nan at node 16 (x=-3, y=-0.666667")));
  auto d = std::make_shared<Dynamics>(*c.dyn);
  d->f0[0] = Source::sub_field({0}, std::vector<double>(9, 1.0));
  Stage st{"s", 0, 0.1, d, Source::constant(-kInf), Source::constant(1.0), Source::constant(1.0), {}};
  EXPECT_THAT([&] { solve_stage(c.grid, st); },
              ThrowsMessage<SolveError>(HasSubstr("f0[0] cannot be a field of some axes")));
}

}  // namespace

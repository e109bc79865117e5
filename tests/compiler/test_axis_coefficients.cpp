// Dynamics coefficients of one state axis reach the runtime as axis fields
// (rt::Source::axis_field): which coefficients qualify, and that their
// values are those of the whole grid's field at every node, bit for bit, on
// a whole grid and on a rank's part of it.
#include "compiler/lower/field.hpp"
#include "compiler/lower/lower.hpp"
#include "compiler/lower/solve_plan.hpp"
#include "helpers.hpp"

#include <cstring>

namespace hjc::test {
namespace {

// The planar quadrotor's shape: coefficients of vx, vy, omega, sin(phi),
// cos(phi); one of two axes (x * vy) and one of t stay whole-grid fields.
const char* kQuad = R"(
system quad {
  state {
    x in [-2, 2] nodes 7
    vx in [-1, 1] nodes 6
    phi in [-pi, pi] nodes 8 periodic
    omega in [-1, 1] nodes 5
  }
  control T1 in [0, 1]
  control T2 in [0, 1]
  disturbance w in [-0.1, 0.1]
  dynamics {
    x' = vx + 0.1 * x * omega
    vx' = -(T1 + T2) * sin(phi) / 0.5 + w
    phi' = omega
    omega' = (T2 - T1) * 0.3 * (1 + 0.1 * t) + w * cos(phi)
  }
}
pred p = 1 - abs(x)
spec s = G[0,1] p
)";

TEST(AxisCoefficients, OnlyFieldsOfOneStateQualify) {
  const Model m = model_of(kQuad);
  const LoweredDynamics d = lower_dynamics(m.system);
  const std::size_t dims = 4;
  EXPECT_FALSE(coefficient_axis(d.f0[0], dims));                      // vx + 0.1 x omega: two axes
  EXPECT_EQ(coefficient_axis(d.f0[2], dims), std::optional<std::size_t>(3));  // omega
  EXPECT_EQ(coefficient_axis(d.G[1 * 2 + 0], dims), std::optional<std::size_t>(2));  // -sin(phi) / 0.5
  EXPECT_FALSE(coefficient_axis(d.G[3 * 2 + 0], dims));               // depends on t
  EXPECT_EQ(coefficient_axis(d.D[3], dims), std::optional<std::size_t>(2));  // cos(phi)
  EXPECT_FALSE(coefficient_axis(d.D[1], dims));                       // the constant 1
}

void expect_same_values(const Model& m, const rt::Grid& grid) {
  const LoweredDynamics lowered = lower_dynamics(m.system);
  const auto dyn = materialize(lowered, m.system, grid);
  std::size_t axis_fields = 0;
  auto check = [&](const LoweredSource& ls, const rt::Source& s, const std::string& what) {
    if (s.kind != rt::Source::Kind::axis_field) return;
    ++axis_fields;
    std::vector<double> whole(grid.size());
    evaluate_field(ls.expr, grid, ls.at, StageValues{}, whole);
    for (std::size_t i = 0; i < grid.size(); ++i) {
      const double v = (*s.data)[grid.multi(i)[static_cast<std::size_t>(s.axis)]];
      ASSERT_EQ(std::memcmp(&v, &whole[i], sizeof v), 0) << what << " at node " << i;
    }
  };
  for (std::size_t i = 0; i < lowered.f0.size(); ++i) check(lowered.f0[i], dyn->f0[i], fmt::format("f0[{}]", i));
  for (std::size_t i = 0; i < lowered.G.size(); ++i) check(lowered.G[i], dyn->G[i], fmt::format("G[{}]", i));
  for (std::size_t i = 0; i < lowered.D.size(); ++i) check(lowered.D[i], dyn->D[i], fmt::format("D[{}]", i));
  EXPECT_EQ(axis_fields, 4u);  // omega, -sin(phi) / 0.5 for T1 and T2, cos(phi)
}

TEST(AxisCoefficients, ValuesAreTheWholeGridFieldsBitForBit) {
  const Model m = model_of(kQuad);
  expect_same_values(m, rt::Grid(grid_axes(m.system)));
}

TEST(AxisCoefficients, OnARanksPartToo) {
  // a part as a rank holds it: phi (periodic) split with halos wrapping below 0
  const Model m = model_of(kQuad);
  rt::GridPart part;
  part.origin = {0, 2, -3, 1};
  part.extent = {7, 4, 7, 4};
  part.halo_lo = {false, true, true, true};
  part.halo_hi = {false, false, true, false};
  expect_same_values(m, rt::Grid(grid_axes(m.system), part));
}

}  // namespace
}  // namespace hjc::test

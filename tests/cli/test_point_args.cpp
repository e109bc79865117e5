// The command-line point parser (cli/point_args.hpp) that eval
// --at, simulate --from and plot --slice share.
#include "cli/point_args.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace {

using hjc::cli::Assignments;

std::string error_of(const std::string& text, Assignments into = {}) {
  try {
    hjc::cli::parse_assignments(text, "--from", into);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(PointArgs, ParsesInOrderWithSpaces) {
  Assignments a;
  hjc::cli::parse_assignments(" x = 1 , y=-2e-1,", "--from", a);
  hjc::cli::parse_assignments("z=3", "--from", a);
  EXPECT_EQ(a, (Assignments{{"x", 1.0}, {"y", -0.2}, {"z", 3.0}}));
}

TEST(PointArgs, RefusesWhatIsNotAPoint) {
  EXPECT_EQ(error_of("x"), "--from: expected name=value, got 'x'");
  EXPECT_EQ(error_of("=1"), "--from: expected name=value, got '=1'");
  EXPECT_EQ(error_of("x=abc"), "--from x: 'abc' is not a finite number");
  EXPECT_EQ(error_of("x="), "--from x: '' is not a finite number");
  EXPECT_EQ(error_of("x=inf"), "--from x: 'inf' is not a finite number");
  EXPECT_EQ(error_of("x=1e999"), "--from x: '1e999' is not a finite number");
  EXPECT_EQ(error_of("x=1,x=2"), "--from: x is given twice");
  EXPECT_EQ(error_of("x=2", {{"x", 1.0}}), "--from: x is given twice");
  EXPECT_EQ(hjc::cli::parse_number("-0.5", "--dt"), -0.5);
  EXPECT_THROW(hjc::cli::parse_number("0.5s", "--dt"), std::invalid_argument);
}

std::string names_error(const Assignments& given, const std::vector<std::string>& states) {
  try {
    hjc::cli::check_state_names(given, states);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

// Every unknown name at once, in the order given, each with the state
// meant; a name in the wrong case says that names are case-sensitive.
TEST(PointArgs, UnknownStatesAreNamedWithTheStateMeant) {
  const std::vector<std::string> xv = {"x", "v"};
  EXPECT_EQ(names_error({{"x", 0}, {"v", 1}}, xv), "(no error)");
  EXPECT_EQ(names_error({{"X", 0}, {"V", 0}}, xv),
            "unknown states 'X' (did you mean 'x'?) and 'V' (did you mean 'v'?); state names are "
            "case-sensitive; the states are x, v");
  EXPECT_EQ(names_error({{"x", 0}, {"V", 0}}, xv),
            "unknown state 'V' (did you mean 'v'?); state names are case-sensitive; the states are x, v");
  EXPECT_EQ(names_error({{"y", 0}}, {"x"}), "unknown state 'y'; the states are x");
  EXPECT_EQ(names_error({{"pxx", 0}, {"q", 0}, {"Py", 0}}, {"px", "py"}),
            "unknown states 'pxx' (did you mean 'px'?), 'q' and 'Py' (did you mean 'py'?); state names are "
            "case-sensitive; the states are px, py");
}

}  // namespace

#pragma once
// Command-line points: "px=1,py=-2" -> (name, value) pairs, and numbers that
// must be finite (monitor --time, --dt, certify --margin). The one parser of
// every command that takes a point or a slice (eval --at, simulate --from,
// plot --slice).
#include <string>
#include <utility>
#include <vector>

namespace hjc::cli {

/// (name, value) in the order given.
using Assignments = std::vector<std::pair<std::string, double>>;

/// `s` without the white space at its ends.
std::string trimmed(std::string s);

/// A finite number; throws std::invalid_argument "WHAT: 'TEXT' is not a finite number".
double parse_number(const std::string& text, const std::string& what);

/// "name=value,name=value" (spaces allowed around items and '='), added to
/// `into`; `option` names the option in messages ("--from"). Throws
/// std::invalid_argument for an item without a name or '=' ("--from:
/// expected name=value, got 'x'"), a value that is not a finite number
/// ("--from x: 'abc' is not a finite number") and a name already in `into`
/// ("--from: x is given twice").
void parse_assignments(const std::string& text, const std::string& option, Assignments& into);

/// Throws std::invalid_argument naming every name of `given` that is not a
/// state of `states`, each with the closest state when one is close (names
/// are case-sensitive: `X` for `x` says so): "unknown states 'X' (did you
/// mean 'x'?) and 'V' (did you mean 'v'?); state names are case-sensitive;
/// the states are x, v". Nothing when every name is a state.
void check_state_names(const Assignments& given, const std::vector<std::string>& states);

}  // namespace hjc::cli

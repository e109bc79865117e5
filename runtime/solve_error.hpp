#pragma once
// The one exception type of the runtime.

#include <cstddef>
#include <stdexcept>
#include <string>

namespace hjc::rt {

/// A numerical or resource failure of a solve: NaN in a coefficient, tube or
/// value, a non-finite terminal value, memory over the limit, malformed input.
/// `stage()` is the stage's index in the group passed to solve_group.
class SolveError : public std::runtime_error {
 public:
  SolveError(std::size_t stage, const std::string& message)
      : std::runtime_error(message), stage_(stage) {}
  std::size_t stage() const { return stage_; }

 private:
  std::size_t stage_;
};

}  // namespace hjc::rt

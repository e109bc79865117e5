#pragma once
// The error of value-function files (runtime/io/value_file.hpp).

#include <stdexcept>

namespace hjc::rt {

/// An HDF5 file that cannot be written or read, or is not an hjc file;
/// what() says which file and why.
class ValueFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace hjc::rt

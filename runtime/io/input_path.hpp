#pragma once
// What is at a path a reader is about to open, before it opens it: a FIFO
// would block the reader for ever and a directory reads as nothing, so
// each is named instead (the value-file reader, the trace CSV reader).

#include <optional>
#include <string>

namespace hjc::rt {

/// Why `path` cannot be read as `what` ("a value file", "a trace CSV"), or
/// nothing when it is a regular file: "no such file", "a loop of symbolic
/// links", "a directory, not <what>", "not a regular file (a FIFO, a device
/// or a socket)", or the system's words.
std::optional<std::string> input_path_problem(const std::string& path, const std::string& what);

}  // namespace hjc::rt

#pragma once
// The pieces of the Python module `hjc._hjc`, one file each: errors
// (exception types and their translation), front (parse / check / plan and
// their objects), solution (Solution and load), compile. Every binding calls
// the C++ library (include/hjc/hjc.hpp) and only converts arguments and
// results; module.cpp puts them together.

#include <hjc/hjc.hpp>

#include <pybind11/pybind11.h>

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

namespace hjc::py {

namespace pyb = pybind11;

void bind_errors(pyb::module_& m);
void bind_front(pyb::module_& m);
void bind_solution(pyb::module_& m);
void bind_compile(pyb::module_& m);

/// str or os.PathLike -> a filesystem path (os.fspath); TypeError otherwise.
std::string fspath(const pyb::handle& path);

/// Issues every warning as a Python `hjc.SpecWarning` (rendered against
/// `source` with carets). Throws pybind11::error_already_set when a warnings
/// filter turns one into an error. Needs the GIL.
void warn(const std::vector<Diagnostic>& warnings, const SourceFile* source);

/// The `clock_samples` keyword (None: PlanOptions' default); ValueError
/// outside 1..4096, the range of `--clock-samples`.
std::size_t clock_samples_of(const std::optional<int>& n);

/// hjc.Cancelled: raised when a compile's `stop` callable asked it to stop.
pyb::handle cancelled_type();

}  // namespace hjc::py

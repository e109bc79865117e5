#pragma once
// The pieces of the Python module `hjc._hjc`, one file each: errors
// (exception types and their translation), front (parse / check / plan and
// their objects), solution (Solution and load), compile, behaviour
// (PlanController, simulate, certify, monitor). Every binding calls
// the C++ library (include/hjc/hjc.hpp) and only converts arguments and
// results; module.cpp puts them together.

#include <hjc/hjc.hpp>

#include <pybind11/numpy.h>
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
void bind_behaviour(pyb::module_& m);

/// str or os.PathLike -> a filesystem path (os.fspath); TypeError otherwise,
/// ValueError for a path with a NUL byte (C would read it only up to there).
std::string fspath(const pyb::handle& path);
/// ValueError when `path` holds a NUL byte (`what` names the argument).
void check_no_nul(const std::string& path, const char* what = "path");

/// A Model from a Model, a SpecFile, a path or spec text (what hjc.check and
/// hjc.plan take); raises hjc.DiagnosticError. Issues no warnings.
std::shared_ptr<Model> model_of(const pyb::handle& source);

/// A numpy shape as Python prints it: "(3,)", "(2, 3)", "()".
std::string shape_text(const pyb::array& a);

/// Issues every warning as a Python `hjc.SpecWarning` (rendered against
/// `source` with carets). Throws pybind11::error_already_set when a warnings
/// filter turns one into an error. Needs the GIL.
void warn(const std::vector<Diagnostic>& warnings, const SourceFile* source);

/// The `clock_samples` keyword (None: PlanOptions' default); ValueError
/// outside 1..4096, the range of `--clock-samples`.
std::size_t clock_samples_of(const std::optional<int>& n);

/// Whether every stage snapshot's values are in memory (not so for
/// hjc.load(path, with_stages=False), nor for a compile that wrote its
/// snapshots to its file as it went).
bool stages_in_memory(const Solution& sol);
/// ValueError: `what` has no values in memory; says to hjc.load `path` (the
/// Solution's file; empty: unknown).
[[noreturn]] void not_in_memory(const std::string& what, const std::string& path);
/// A Python Solution's `path` attribute (its file), or "".
std::string path_of(const pyb::handle& solution);

/// hjc.Cancelled: raised when a compile's `stop` callable asked it to stop.
pyb::handle cancelled_type();

}  // namespace hjc::py

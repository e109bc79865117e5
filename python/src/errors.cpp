// Exception types of the Python module and the translation of the library's
// C++ exceptions into them:
//   hjc::DiagnosticError -> hjc.DiagnosticError (ValueError): the message is
//       the rendered diagnostics (file:line:column, the line, a caret);
//       .diagnostics is the list of hjc.Diagnostic
//   hjc::SolveFailure    -> hjc.SolveError (RuntimeError), .memory
//   rt::ValueFileError   -> hjc.ValueFileError (OSError)
//   rt::OutsideGrid      -> hjc.OutsideGrid (ValueError)
//   hjc::TraceError      -> hjc.TraceError (ValueError): a bad trace (CSV or
//       arrays) for monitor / simulate's recorded disturbance
// std::invalid_argument and the rest keep pybind11's mapping (ValueError, ...).
#include "bindings.hpp"

#include <fmt/format.h>
#include <pybind11/stl.h>

namespace hjc::py {

namespace {

// Module-lifetime references to the exception types (the module owns them).
PyObject* g_diagnostic_error = nullptr;
PyObject* g_solve_error = nullptr;
PyObject* g_cancelled = nullptr;
PyObject* g_value_file_error = nullptr;
PyObject* g_outside_grid = nullptr;
PyObject* g_spec_warning = nullptr;
PyObject* g_trace_error = nullptr;

PyObject* new_exception(pyb::module_& m, const char* name, PyObject* base, const char* doc) {
  const std::string full = std::string("hjc.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(full.c_str(), doc, base, nullptr);
  if (!type) throw pyb::error_already_set();
  m.add_object(name, pyb::handle(type));  // steals nothing: add_object increfs
  return type;
}

/// Raises `type(message)` with extra attributes set on the instance.
void raise_with(PyObject* type, const std::string& message, const pyb::dict& attrs) {
  pyb::object inst = pyb::reinterpret_borrow<pyb::object>(type)(message);
  for (auto item : attrs) pyb::setattr(inst, item.first, item.second);
  PyErr_SetObject(type, inst.ptr());
}

}  // namespace

pyb::handle cancelled_type() { return g_cancelled; }

void check_no_nul(const std::string& path, const char* what) {
  if (path.find('\0') != std::string::npos)
    throw pyb::value_error(fmt::format("{} contains an embedded null byte (NUL at offset {}); no file name can hold one",
                                       what, path.find('\0')));
}

std::string fspath(const pyb::handle& path) {
  pyb::object p = pyb::module_::import("os").attr("fspath")(path);
  if (!pyb::isinstance<pyb::str>(p)) throw pyb::type_error("a path must be str or os.PathLike of str");
  std::string s = p.cast<std::string>();
  check_no_nul(s);
  return s;
}

std::string shape_text(const pyb::array& a) {
  std::vector<std::string> dims;
  for (pyb::ssize_t k = 0; k < a.ndim(); ++k) dims.push_back(std::to_string(a.shape(k)));
  if (dims.size() == 1) return "(" + dims[0] + ",)";
  return fmt::format("({})", fmt::join(dims, ", "));
}

std::size_t clock_samples_of(const std::optional<int>& n) {
  if (!n) return PlanOptions{}.clock_samples;
  if (*n < 1 || *n > 4096) throw pyb::value_error("clock_samples must be in 1..4096, not " + std::to_string(*n));
  return static_cast<std::size_t>(*n);
}

void warn(const std::vector<Diagnostic>& warnings, const SourceFile* source) {
  for (const auto& w : warnings) {
    const std::string text = render(w, source);
    if (PyErr_WarnEx(g_spec_warning, text.c_str(), 1) != 0) throw pyb::error_already_set();
  }
}

void bind_errors(pyb::module_& m) {
  g_diagnostic_error = new_exception(
      m, "DiagnosticError", PyExc_ValueError,
      "Errors in spec text: the message is every diagnostic rendered with file:line:column, the line and a caret; "
      ".diagnostics is the list of hjc.Diagnostic.");
  g_solve_error = new_exception(m, "SolveError", PyExc_RuntimeError,
                                "A resource or numerical failure of a solve (memory over the limit, NaN); .memory is "
                                "True when it was refused for memory before allocating.");
  g_cancelled = new_exception(m, "Cancelled", g_solve_error,
                              "compile() stopped because its stop callable returned True; nothing was written.");
  g_value_file_error =
      new_exception(m, "ValueFileError", PyExc_OSError, "A .h5 value file that cannot be read or written.");
  g_outside_grid = new_exception(m, "OutsideGrid", PyExc_ValueError, "A point outside the solution's grid.");
  g_spec_warning =
      new_exception(m, "SpecWarning", PyExc_UserWarning, "A warning about a spec (rendered with file:line:column).");
  g_trace_error = new_exception(m, "TraceError", PyExc_ValueError,
                                "A bad trace (hjc.monitor's, or simulate's recorded disturbance): a missing column, "
                                "times that do not increase, a span that does not cover the spec's horizon; the "
                                "message names the file (and line) or the column.");

  // Local: applies to this module's functions only, not to other pybind11 modules.
  pyb::register_local_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const DiagnosticError& e) {
      pyb::dict attrs;
      attrs["diagnostics"] = pyb::cast(e.diagnostics());
      raise_with(g_diagnostic_error, e.render(), attrs);
    } catch (const SolveFailure& e) {
      pyb::dict attrs;
      attrs["memory"] = e.memory;
      raise_with(g_solve_error, e.what(), attrs);
    } catch (const rt::ValueFileError& e) {
      PyErr_SetString(g_value_file_error, e.what());
    } catch (const rt::OutsideGrid& e) {
      PyErr_SetString(g_outside_grid, e.what());
    } catch (const TraceError& e) {
      PyErr_SetString(g_trace_error, e.what());
    }
  });
}

}  // namespace hjc::py

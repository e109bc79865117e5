// hjc._hjc: the compiled half of the Python package `hjc` (python/hjc/
// __init__.py re-exports it). A thin layer over the C++ library: parse,
// check, plan, compile, Solution, load, and behaviour/'s PlanController,
// simulate, certify, monitor.
#include "bindings.hpp"

PYBIND11_MODULE(_hjc, m) {
  m.doc() = "hjc: timed STL -> Hamilton-Jacobi reachability value functions (the C++ library's Python binding)";
  m.attr("__version__") = hjc::version_string();
  m.attr("__commit__") = hjc::version_commit();
  hjc::py::bind_errors(m);
  hjc::py::bind_front(m);
  hjc::py::bind_solution(m);
  hjc::py::bind_compile(m);
  hjc::py::bind_behaviour(m);
}

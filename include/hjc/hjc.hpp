#pragma once
// hjc: the one public header of the hjc library (find_package(hjc), target
// hjc::hjc). Everything the `hjc` command line does goes through what this
// header declares:
//
//   hjc::SpecFile ast   = hjc::parse_file("specs/drone.stl");   // or parse_string
//   hjc::Model    model = hjc::check(ast);                      // throws DiagnosticError
//   hjc::Plan     plan  = hjc::plan(model, "comm_or_land");
//   hjc::Solution sol   = hjc::solve(plan, hjc::SolveOptions{.threads = 2});
//   double v = sol.value({-5.0, 0.0}, /*t=*/0.0);
//
// The headers below are installed under include/hjc/<folder>/ and are part of
// the API only through the names this header's functions use.

#include "compiler/version.hpp"
#include "grammar/source.hpp"
#include "runtime/memory.hpp"

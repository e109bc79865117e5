#pragma once
// hjc: the one public header of the hjc library (find_package(hjc), target
// hjc::hjc). Everything the `hjc` command line does goes through what this
// header declares:
//
//   hjc::SpecFile ast   = hjc::parse_file("specs/drone.stl");  // or parse_string(text)
//   hjc::Model    model = hjc::build_model(ast);                            // throws DiagnosticError
//   hjc::Plan     plan  = hjc::plan(model, "comm_or_land");
//   hjc::Solution sol   = hjc::solve(model, plan, hjc::SolveOptions{.threads = 2});
//   double v = sol.value({-5.0, 0.0}, /*t=*/0.0);      // > 0: the spec can be guaranteed
//   Eigen::VectorXd g = sol.gradient({-5.0, 0.0});
//   Eigen::VectorXd u = sol.control({-5.0, 0.0});      // optimal control there
//   sol.save("drone.h5");  /  hjc::Solution::load("drone.h5")
//   hjc::PlanController ctl(sol);                       // the controller across the plan
//   hjc::Simulation run = hjc::simulate(ctl, {3.0, 3.0});  // worst-case closed loop
//   double rho = hjc::robustness(model, "comm_or_land", run.trace);
//
// Errors: hjc::DiagnosticError (spec text; render() prints file:line:col with
// a caret), hjc::SolveFailure (memory, NaN, interrupted), rt::ValueFileError
// (files), rt::OutsideGrid (a point outside the grid).
//
// The headers below are installed under include/hjc/<folder>/ and are part of
// the API through the names these functions use.

#include "behaviour/certify.hpp"
#include "behaviour/controller.hpp"
#include "behaviour/monitor.hpp"
#include "behaviour/simulate.hpp"
#include "behaviour/trace.hpp"
#include "compiler/solve.hpp"
#include "compiler/build/build_model.hpp"
#include "compiler/compile.hpp"
#include "compiler/model/model.hpp"
#include "compiler/plan/plan.hpp"
#include "compiler/plan/planner.hpp"
#include "compiler/solution.hpp"
#include "compiler/version.hpp"
#include "grammar/ast.hpp"
#include "grammar/parse.hpp"
#include "grammar/source.hpp"
#include "runtime/io/value_file.hpp"
#include "runtime/memory.hpp"

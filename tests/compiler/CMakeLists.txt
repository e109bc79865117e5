# Compiler tests: semantic validation (error), check (unit), plans and lowered plans
# (golden), not-exactly-decomposable
# diagnostics (error), and the exactness of the rules against the augmented
# dynamic program (numerics).
# labelled `grammar` too: scripts/sanitize.sh runs the front end by that label
hjc_add_gtest(test_validate LABELS error grammar SOURCES test_validate.cpp LIBS hjc::compiler)
hjc_add_gtest(test_compiler_check LABELS unit SOURCES test_check.cpp LIBS hjc::compiler)
# what a solve is told before it starts: the step estimate (a lower bound of the solver's steps), the refusal
# of a horizon of too many steps and of predicates that are not finite, stencil warnings, the solver's own guard
hjc_add_gtest(test_compiler_preflight LABELS unit error numerics SOURCES test_preflight.cpp LIBS hjc::compiler)
hjc_add_gtest(test_compiler_golden LABELS golden SOURCES test_plan_golden.cpp LIBS hjc::compiler)
hjc_add_gtest(test_compiler_lowered LABELS golden SOURCES test_lowered_golden.cpp LIBS hjc::compiler)
hjc_add_gtest(test_compiler_errors LABELS error SOURCES test_plan_errors.cpp LIBS hjc::compiler)
hjc_add_gtest(test_compiler_exact LABELS numerics SOURCES test_exact_rules.cpp LIBS hjc::compiler)
# the same file, its slow cases (three bookkeeping coordinates)
hjc_add_gtest(test_compiler_exact_slow LABELS numerics slow SOURCES test_exact_rules.cpp LIBS hjc::compiler)
target_compile_definitions(test_compiler_exact_slow PRIVATE HJC_EXACT_SLOW=1)
# the memory construction: the known 1-D answer, memory states in plans, the estimate
hjc_add_gtest(test_compiler_memory LABELS numerics SOURCES test_memory.cpp LIBS hjc::compiler)
hjc_add_gtest(test_compiler_axis_coefficients LABELS unit SOURCES test_axis_coefficients.cpp LIBS hjc::compiler)
# the differential exactness checker: random formulas, planned and solved,
# against a brute-force lattice game (lattice_game.hpp), unbounded windows
# [a, inf) included (solved to convergence; the lattice truncated at two
# horizons); the slow one runs 25,000 1-D formulas and 600 2-D ones, and
# 7,500 1-D and 60 2-D ones with unbounded windows (about 5 minutes)
hjc_add_gtest(test_exactness_checker LABELS numerics SOURCES test_exactness_checker.cpp LIBS hjc::compiler)
hjc_add_gtest(test_exactness_checker_slow LABELS numerics slow SOURCES test_exactness_checker.cpp LIBS hjc::compiler)
target_compile_definitions(test_exactness_checker_slow PRIVATE HJC_CHECKER_SLOW=1)
# a nested temporal target beside an outer G: the closed-form cases and the hand-over clock's convergence
hjc_add_gtest(test_compiler_nested_under_g LABELS numerics SOURCES test_nested_under_g.cpp LIBS hjc::compiler)
# the error estimate's pieces: the coarser grid, prolongation, closing, the stored rounding, the estimator
hjc_add_gtest(test_compiler_error_estimate LABELS unit numerics SOURCES test_error_estimate.cpp LIBS hjc::compiler)

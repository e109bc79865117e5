// What `hjc compile FILE [SPEC]` does, summary included, through the public
// header alone (the acceptance test of the library as the CLI's equal).
#include <hjc/hjc.hpp>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  hjc::CompileRequest request{.spec_file = argv[1], .spec = argc > 2 ? argv[2] : ""};
  request.solve.threads = 2;
  request.before_solve = [](const hjc::Compiled& c) {
    std::fputs(hjc::render(c.warnings, c.model.source.get()).c_str(), stderr);
  };
  try {
    const hjc::Compiled c = hjc::compile(request);
    std::printf("V(., 0) in [%.4g, %.4g], V > 0 on %.1f%% of the grid\n", c.summary.v_min, c.summary.v_max,
                100.0 * c.summary.positive_share);
    std::printf("wrote %s\n", c.output_path.c_str());
  } catch (const hjc::DiagnosticError& e) {
    std::fputs(e.render().c_str(), stderr);
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

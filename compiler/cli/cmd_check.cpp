// `hjc check FILE...`: parse and check spec files, print a summary or the
// diagnostics. (Front-end work fills in the checks.)
#include "compiler/cli/command.hpp"
#include "grammar/source.hpp"

#include <fmt/core.h>

#include <string>
#include <vector>

namespace hjc::cli {

void add_check_command(CLI::App& app, ExitCode& code) {
  auto* cmd = app.add_subcommand("check", "Parse and check spec files; print a summary per file");
  auto files = std::make_shared<std::vector<std::string>>();
  cmd->add_option("files", *files, "Spec files")->required();
  cmd->callback([files, &code] {
    int status = 0;
    for (const auto& path : *files) {
      try {
        auto source = SourceFile::read(path);
        fmt::print("{}: read {} bytes\n", path, source->text().size());
      } catch (const std::exception& e) {
        fmt::print(stderr, "{}: error: {}\n", path, e.what());
        status = 1;
      }
    }
    code.value = status;
  });
}

}  // namespace hjc::cli

// ember: parse arguments, run one subcommand, report errors. Nothing else.
#include <iostream>

#include "cli/commands.h"
#include "vk/context.h"

int main(int argc, char** argv) {
  CLI::App app{"ember: renderer for heterogeneous emissive volumes (Vulkan compute)"};
  app.require_subcommand(1);
  ember::cli::addRenderCommand(app);
  ember::cli::addInfoCommand(app);
  ember::cli::addCompareCommand(app);
  ember::cli::addMkvolCommand(app);
  ember::cli::addConvergeCommand(app);
  ember::cli::addStudy1dCommand(app);
  ember::cli::addBenchCommand(app);
  ember::cli::addMergeCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "ember: error: " << e.what() << "\n";
    return 1;
  }
  if (ember::vkx::validationMessageCount() > 0) {
    std::cerr << "ember: error: " << ember::vkx::validationMessageCount() << " Vulkan validation message(s)\n";
    return 3;
  }
  return ember::cli::gExitCode;
}

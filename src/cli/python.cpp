#include "cli/python.h"

#include <fmt/format.h>

#include <cstdlib>
#include <iostream>

#ifndef EMBER_TOOLS_DIR
#define EMBER_TOOLS_DIR "tools"
#endif

namespace ember::cli {

namespace {

std::string findPython() {
  if (const char* p = std::getenv("EMBER_PYTHON")) return p;
  // Debian's python3-matplotlib belongs to the system interpreter, which a
  // pyenv or venv `python3` on PATH may hide.
  if (std::filesystem::exists("/usr/bin/python3")) return "/usr/bin/python3";
  return "python3";
}

}  // namespace

void runPlotScript(const std::string& script, const std::vector<std::string>& args, const std::filesystem::path& data) {
  const char* toolsEnv = std::getenv("EMBER_TOOLS_DIR");
  std::filesystem::path path = std::filesystem::path(toolsEnv ? toolsEnv : EMBER_TOOLS_DIR) / script;
  std::string cmd = fmt::format("'{}' '{}'", findPython(), path.string());
  for (const std::string& a : args) cmd += fmt::format(" '{}'", a);
  if (std::system(cmd.c_str()) != 0)
    std::cerr << fmt::format("ember: warning: plotting failed ({}); {} has the data\n", cmd, data.string());
}

}  // namespace ember::cli

// Running the plotting scripts in tools/ (matplotlib) from CLI commands.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace ember::cli {

// Runs tools/SCRIPT with `args` under the system Python; on failure warns that
// `data` still holds the results (plots are optional, the data is not).
void runPlotScript(const std::string& script, const std::vector<std::string>& args, const std::filesystem::path& data);

}  // namespace ember::cli

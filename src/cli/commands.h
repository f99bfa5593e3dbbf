// Each subcommand registers itself on the CLI11 app; its callback sets the exit code.
#pragma once
#include <CLI/CLI.hpp>

namespace ember::cli {

extern int gExitCode;

void addRenderCommand(CLI::App& app);
void addInfoCommand(CLI::App& app);
void addCompareCommand(CLI::App& app);
void addMkvolCommand(CLI::App& app);
void addConvergeCommand(CLI::App& app);
void addStudy1dCommand(CLI::App& app);
void addBenchCommand(CLI::App& app);
void addMergeCommand(CLI::App& app);

}  // namespace ember::cli

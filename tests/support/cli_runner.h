// Runs the ember binary for CLI tests and captures its exit code and output.
#pragma once
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace ember::test {

struct CliResult {
  int exitCode = -1;
  std::string out, err;
  std::vector<std::string> errLines() const {
    std::vector<std::string> lines;
    std::istringstream s(err);
    for (std::string l; std::getline(s, l);)
      if (!l.empty()) lines.push_back(l);
    return lines;
  }
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// `args` is appended to the binary path as shell words; `env` (shell words
// NAME=value) is set for the command only.
inline CliResult runEmber(const std::string& args, const std::filesystem::path& workDir, const std::string& env = "") {
  std::filesystem::create_directories(workDir);
  auto out = workDir / "stdout.txt", err = workDir / "stderr.txt";
  std::string cmd = std::string("cd '") + workDir.string() + "' && " + env + " '" + EMBER_BINARY + "' " + args + " >'" +
                    out.string() + "' 2>'" + err.string() + "' </dev/null";
  int status = std::system(cmd.c_str());
  CliResult r;
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

// An empty folder for one test's files: <tmp>/<suite>/<name>, cleared first.
inline std::filesystem::path freshWorkDir(const std::string& suite, const std::string& name) {
  std::filesystem::path d = std::filesystem::temp_directory_path() / suite / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline void writeText(const std::filesystem::path& p, const std::string& text) { std::ofstream(p) << text; }

}  // namespace ember::test

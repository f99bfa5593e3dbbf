// An EXR's attributes (ember:spp and the rest) as strings, for CLI tests.
#pragma once
#include <filesystem>
#include <map>
#include <string>

#include "io/exr.h"

namespace ember::test {

inline std::map<std::string, std::string> attributesOf(const std::filesystem::path& exr) {
  std::map<std::string, std::string> attr;
  readExr(exr, &attr);
  return attr;
}

}  // namespace ember::test

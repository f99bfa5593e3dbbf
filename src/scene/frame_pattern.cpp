#include "scene/frame_pattern.h"

#include <fmt/format.h>

#include "scene/scene.h"

namespace ember {

bool hasFramePattern(const std::string& path) { return path.find('#') != std::string::npos; }

std::string substituteFrame(const std::string& path, int frame) {
  const size_t end = path.find_last_of('#');
  if (end == std::string::npos) return path;
  size_t begin = end;
  while (begin > 0 && path[begin - 1] == '#') --begin;
  const int width = int(end - begin + 1);
  const std::string number = frame < 0 ? fmt::format("-{:0{}d}", -frame, width) : fmt::format("{:0{}d}", frame, width);
  return path.substr(0, begin) + number + path.substr(end + 1);
}

std::pair<int, int> parseFrameRange(const std::string& where, const std::string& text) {
  auto number = [&](const std::string& s) {
    size_t used = 0;
    int v = 0;
    try {
      v = std::stoi(s, &used);
    } catch (...) {
      used = 0;
    }
    if (s.empty() || used != s.size())
      throw InputError(fmt::format("{} {}: must be FIRST-LAST or one frame number", where, text));
    return v;
  };
  const size_t dash = text.find('-', 1);  // a leading '-' is a sign
  if (dash == std::string::npos) {
    int f = number(text);
    return {f, f};
  }
  const int a = number(text.substr(0, dash)), b = number(text.substr(dash + 1));
  if (b < a) throw InputError(fmt::format("{} {}: the last frame comes before the first", where, text));
  if (int64_t(b) - a >= 100000) throw InputError(fmt::format("{} {}: more than 100000 frames", where, text));
  return {a, b};
}

}  // namespace ember

// Frame sequences: a run of '#' in a path stands for the frame number,
// zero-padded to the run's length ("fire.####.vdb", frame 12 -> "fire.0012.vdb"),
// as Houdini's and Blender's caches number their files.
#pragma once
#include <string>
#include <utility>

namespace ember {

// Whether `path` holds a run of '#'.
bool hasFramePattern(const std::string& path);
// `path` with its (last) run of '#' replaced by `frame`, padded to the run's
// length; unchanged when it has none. Negative frames keep their sign.
std::string substituteFrame(const std::string& path, int frame);
// "A-B" (inclusive, A <= B) or "N"; throws InputError naming `where`.
std::pair<int, int> parseFrameRange(const std::string& where, const std::string& text);

}  // namespace ember

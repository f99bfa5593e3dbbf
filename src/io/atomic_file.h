// Writing a file so that an interruption never destroys the previous one: the
// bytes go to a temporary file in the same folder (rename is atomic only
// within a filesystem), which is then renamed over the target.
#pragma once
#include <filesystem>
#include <stdexcept>
#include <string_view>
#include <vector>

namespace ember {

// A file that cannot be written (the message names it).
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Next to `target`, a fresh name for every call (host, pid, 64 random bits), with
// the same extension (OIIO picks an image format by it).
std::filesystem::path temporaryPathFor(const std::filesystem::path& target);

// Moves a finished temporary file over `target`; removes it and throws OutputError on failure.
void replaceWith(const std::filesystem::path& tmp, const std::filesystem::path& target);

// Writes `bytes` to `path` atomically; throws OutputError naming the file.
void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes);
// The same with the bytes in parts, written in order without joining them (a film of GiBs).
void writeFileAtomically(const std::filesystem::path& path, const std::vector<std::string_view>& parts);

}  // namespace ember

// EXR (RGB float32, optional standard-error channels) read and write through
// OpenImageIO, and a tone-mapped sRGB PNG preview. Writes go to a temporary
// file in the same folder that is renamed over the target, so an interrupted
// write never destroys the previous image.
#pragma once
#include <filesystem>
#include <map>
#include <string>
#include <variant>

#include "io/atomic_file.h"
#include "render/image.h"

namespace ember {

using AttributeValue = std::variant<int, float, std::string>;
using Attributes = std::map<std::string, AttributeValue>;

// Channels R, G, B (and stderr.R/G/B when `withError` and the image has them).
void writeExr(const std::filesystem::path& path, const Image& image, const Attributes& attributes, bool withError);
// Reads R, G, B (and stderr.* when present); attributes as strings.
Image readExr(const std::filesystem::path& path, std::map<std::string, std::string>* attributes = nullptr);
// ACES-like filmic curve after 2^exposure, sRGB-encoded 8-bit PNG.
void writePreviewPng(const std::filesystem::path& path, const Image& image, float exposure = 0.0f);

}  // namespace ember

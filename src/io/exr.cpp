#include "io/exr.h"

#include <fmt/format.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>

#include "scene/scene.h"

namespace ember {
namespace {

void writeAtomically(const std::filesystem::path& path, const OIIO::ImageSpec& spec, const void* pixels,
                     OIIO::TypeDesc type) {
  std::filesystem::path tmp = temporaryPathFor(path);
  auto out = OIIO::ImageOutput::create(path.string());
  if (!out) throw OutputError(fmt::format("{}: cannot write this image format ({})", path.string(), OIIO::geterror()));
  if (!out->open(tmp.string(), spec)) {
    std::string err = out->geterror();
    throw OutputError(fmt::format("{}: cannot write ({})", path.string(), err));
  }
  bool ok = out->write_image(type, pixels);
  std::string err = ok ? "" : out->geterror();
  ok = out->close() && ok;
  if (!ok) {
    if (err.empty()) err = out->geterror();
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw OutputError(fmt::format("{}: write failed ({})", path.string(), err));
  }
  replaceWith(tmp, path);
}

}  // namespace

void writeExr(const std::filesystem::path& path, const Image& image, const Attributes& attributes, bool withError) {
  withError = withError && image.stdError.size() == image.rgb.size();
  int nch = withError ? 6 : 3;
  OIIO::ImageSpec spec(int(image.width), int(image.height), nch, OIIO::TypeDesc::FLOAT);
  spec.channelnames = {"R", "G", "B"};
  if (withError) {
    spec.channelnames.insert(spec.channelnames.end(), {"stderr.R", "stderr.G", "stderr.B"});
  }
  spec.attribute("compression", "zip");
  for (auto& [k, v] : attributes) {
    if (auto* i = std::get_if<int>(&v)) spec.attribute(k, *i);
    else if (auto* f = std::get_if<float>(&v)) spec.attribute(k, *f);
    else spec.attribute(k, std::get<std::string>(v));
  }
  std::vector<float> data(size_t(image.width) * image.height * size_t(nch));
  for (size_t i = 0; i < image.rgb.size(); ++i) {
    for (int c = 0; c < 3; ++c) data[i * size_t(nch) + size_t(c)] = image.rgb[i][c];
    if (withError)
      for (int c = 0; c < 3; ++c) data[i * size_t(nch) + 3 + size_t(c)] = image.stdError[i][c];
  }
  writeAtomically(path, spec, data.data(), OIIO::TypeDesc::FLOAT);
}

Image readExr(const std::filesystem::path& path, std::map<std::string, std::string>* attributes) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path.string() + ": image file not found");
  if (std::filesystem::is_directory(path, ec)) throw InputError(path.string() + ": is a directory, not an image");
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) throw InputError(fmt::format("{}: not a readable image ({})", path.string(), OIIO::geterror()));
  const OIIO::ImageSpec& spec = in->spec();
  auto channel = [&](const char* name) {
    for (int c = 0; c < spec.nchannels; ++c)
      if (spec.channelnames[size_t(c)] == name) return c;
    return -1;
  };
  int r = channel("R"), g = channel("G"), b = channel("B");
  if (r < 0 || g < 0 || b < 0) throw InputError(path.string() + ": image has no R, G, B channels");
  int vr = channel("stderr.R"), vg = channel("stderr.G"), vb = channel("stderr.B");
  std::vector<float> data(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, data.data()))
    throw InputError(fmt::format("{}: cannot read pixels ({})", path.string(), in->geterror()));
  Image img;
  img.width = uint32_t(spec.width);
  img.height = uint32_t(spec.height);
  size_t n = size_t(spec.width) * size_t(spec.height), nc = size_t(spec.nchannels);
  img.rgb.resize(n);
  bool var = vr >= 0 && vg >= 0 && vb >= 0;
  if (var) img.stdError.resize(n);
  for (size_t i = 0; i < n; ++i) {
    img.rgb[i] = {data[i * nc + size_t(r)], data[i * nc + size_t(g)], data[i * nc + size_t(b)]};
    if (var) img.stdError[i] = {data[i * nc + size_t(vr)], data[i * nc + size_t(vg)], data[i * nc + size_t(vb)]};
  }
  if (attributes)
    for (const auto& p : spec.extra_attribs) (*attributes)[p.name().string()] = p.get_string();
  return img;
}

void writePreviewPng(const std::filesystem::path& path, const Image& image, float exposure) {
  OIIO::ImageSpec spec(int(image.width), int(image.height), 3, OIIO::TypeDesc::UINT8);
  std::vector<uint8_t> data(image.rgb.size() * 3);
  float k = std::exp2(exposure);
  for (size_t i = 0; i < image.rgb.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      float x = std::max(0.0f, image.rgb[i][c] * k);
      if (!std::isfinite(x)) x = 0.0f;
      float y = std::clamp((x * (2.51f * x + 0.03f)) / (x * (2.43f * x + 0.59f) + 0.14f), 0.0f, 1.0f);
      float s = y <= 0.0031308f ? 12.92f * y : 1.055f * std::pow(y, 1.0f / 2.4f) - 0.055f;
      data[i * 3 + size_t(c)] = uint8_t(std::lround(s * 255.0f));
    }
  writeAtomically(path, spec, data.data(), OIIO::TypeDesc::UINT8);
}

}  // namespace ember

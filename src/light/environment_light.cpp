#include "light/environment_light.h"

#include <cmath>

#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>

#include "io/exr.h"
#include "sampling/alias_table.h"
#include "scene/scene.h"
#include "shared/environment_mapping.h"

namespace ember {

gpu::EnvironmentInfo EnvironmentLight::gpuInfo() const {
  gpu::EnvironmentInfo e{};
  e.env_from_world = glm::mat4(glm::transpose(worldFromEnv));
  e.scale = scale;
  e.present = 1u;
  e.size = glm::uvec2(width, height);
  e.alias_count = uint32_t(alias.size());
  return e;
}

glm::vec3 EnvironmentLight::radiance(glm::vec3 worldDir) const {
  if (!isMap()) return scale;
  glm::uvec2 t = gpu::latlong_texel(glm::transpose(worldFromEnv) * worldDir, glm::uvec2(width, height));
  return scale * texels[size_t(t.y) * width + t.x].radiance;
}

double EnvironmentLight::pdf(glm::vec3 worldDir) const {
  if (!isMap()) return 1.0 / (4.0 * M_PI);
  glm::uvec2 t = gpu::latlong_texel(glm::transpose(worldFromEnv) * worldDir, glm::uvec2(width, height));
  return double(texels[size_t(t.y) * width + t.x].pdf);
}

double EnvironmentLight::texelProbability(uint32_t column, uint32_t row) const {
  return double(texels[size_t(row) * width + column].pdf) * double(gpu::latlong_texel_solid_angle(row, glm::uvec2(width, height)));
}

std::shared_ptr<const EnvironmentLight> constantEnvironment(glm::vec3 radiance) {
  auto e = std::make_shared<EnvironmentLight>();
  e->scale = radiance;
  e->description = fmt::format("constant radiance ({:.3g}, {:.3g}, {:.3g})", radiance.x, radiance.y, radiance.z);
  return e;
}

namespace {

Image halve(const Image& in) {
  Image out;
  out.width = std::max(1u, in.width / 2);
  out.height = std::max(1u, in.height / 2);
  out.rgb.assign(size_t(out.width) * out.height, glm::vec3(0.0f));
  // Each output texel averages the input texels it covers (odd sizes: the last
  // column/row joins the previous output texel), so the mean radiance is kept.
  std::vector<float> count(out.rgb.size(), 0.0f);
  for (uint32_t y = 0; y < in.height; ++y)
    for (uint32_t x = 0; x < in.width; ++x) {
      size_t o = size_t(std::min(y / 2, out.height - 1)) * out.width + std::min(x / 2, out.width - 1);
      out.rgb[o] += in.at(x, y);
      count[o] += 1.0f;
    }
  for (size_t i = 0; i < out.rgb.size(); ++i) out.rgb[i] /= count[i];
  return out;
}

}  // namespace

std::shared_ptr<EnvironmentLight> environmentFromImage(const std::string& where, Image image, glm::vec3 scale,
                                                             const glm::mat3& worldFromEnv,
                                                             const std::function<void(const std::string&)>& warn,
                                                             uint64_t maxTexels) {
  for (size_t i = 0; i < image.rgb.size(); ++i) {
    glm::vec3 v = image.rgb[i];
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(v[c]) || v[c] < 0.0f)
        throw InputError(fmt::format("{}: texel ({}, {}) has value {} in channel {}, must be finite and >= 0", where,
                                     i % image.width, i / image.width, v[c], "RGB"[c]));
  }
  const uint32_t w0 = image.width, h0 = image.height;
  while (uint64_t(image.width) * image.height > maxTexels) image = halve(image);
  if (image.width != w0 && warn)
    warn(fmt::format("{}: {}x{} map halved to {}x{} to fit one storage buffer", where, w0, h0, image.width, image.height));

  auto e = std::make_shared<EnvironmentLight>();
  e->scale = scale;
  e->worldFromEnv = worldFromEnv;
  e->width = image.width;
  e->height = image.height;
  e->texels.resize(image.rgb.size());
  const glm::uvec2 size(image.width, image.height);
  // Texels drawn with probability weight x solid angle; black texels are not in
  // the table, so no rounding can draw one.
  std::vector<AliasEntry> entries;
  for (uint32_t y = 0; y < image.height; ++y)
    for (uint32_t x = 0; x < image.width; ++x) {
      const uint32_t i = y * image.width + x;
      e->texels[i].radiance = image.at(x, y);
      e->texels[i].pdf = 0.0f;
      double w = double(gpu::environment_texel_weight(image.at(x, y))) * double(gpu::latlong_texel_solid_angle(y, size));
      if (w > 0) entries.push_back({i, w}), e->totalWeight += w;
    }
  if (!(e->totalWeight > 0)) throw InputError(where + ": the environment map is black everywhere");
  AliasTable table = buildAliasTable(entries);
  e->alias = std::move(table.slots);
  for (size_t k = 0; k < entries.size(); ++k) {
    const uint32_t i = entries[k].index;
    e->texels[i].pdf = float(table.probability[k] / double(gpu::latlong_texel_solid_angle(i / image.width, size)));
  }
  e->description = fmt::format("map {}x{}, scale ({:.3g}, {:.3g}, {:.3g})", e->width, e->height, scale.x, scale.y, scale.z);
  return e;
}

std::shared_ptr<const EnvironmentLight> loadEnvironment(const std::filesystem::path& sceneFile, const EnvironmentSpec& spec,
                                                        const std::function<void(const std::string&)>& warn) {
  if (!spec.present) return nullptr;
  if (spec.file.empty()) return constantEnvironment(spec.radiance);
  const std::string where = sceneFile.string() + ": environment.file";
  Image image;
  try {
    image = readExr(spec.file);
  } catch (const InputError& e) {
    throw InputError(where + ": " + e.what());
  }
  auto light = environmentFromImage(where + " " + spec.file.string(), std::move(image), spec.scale,
                                    environmentRotation(spec.rotateDeg), warn);
  light->description = spec.file.filename().string() + ", " + light->description;
  return light;
}

glm::mat3 environmentRotation(glm::vec3 r) {
  glm::mat4 m(1.0f);
  m = glm::rotate(m, glm::radians(r.z), glm::vec3(0, 0, 1));
  m = glm::rotate(m, glm::radians(r.y), glm::vec3(0, 1, 0));
  m = glm::rotate(m, glm::radians(r.x), glm::vec3(1, 0, 0));
  return glm::mat3(m);
}

}  // namespace ember

#include "render/render_identity.h"

#include "io/hasher.h"

#include <sstream>

#include <fmt/format.h>

#include "scene/value_text.h"
#include "vk/shader_library.h"

namespace ember {

using value_text::value;

RenderIdentity renderIdentity(const RenderSettings& rs, const VolumeSpec& v, const EnvironmentSpec& env, const BrickGrid& grid) {
  RenderIdentity id;
  auto add = [&](const std::string& name, const std::string& val) { id.fields.emplace_back(name, val); };
  add("film_format", value(kFilmFormatVersion));
  // The shader code computes the samples: another build's (a fix in an
  // estimator) would mix two sample streams in one film.
  add("build.shaders", fmt::format("{:016x}", vkx::shaderSetHash()));

  add("film.width", value(rs.width));
  add("film.height", value(rs.height));
  add("film.jitter", value(rs.pixelJitter));
  const FilmRect crop = rs.filmRect();
  add("film.crop", fmt::format("{} {} {} {}", crop.x, crop.y, crop.width, crop.height));

  add("camera.position", value(rs.camera.position));
  add("camera.look_at", value(rs.camera.lookAt));
  add("camera.up", value(rs.camera.up));
  add("camera.projection", rs.camera.projection == EMBER_PROJECTION_ORTHOGRAPHIC ? "orthographic" : "perspective");
  if (rs.camera.projection == EMBER_PROJECTION_ORTHOGRAPHIC) add("camera.ortho_height", value(rs.camera.orthoHeight));
  else add("camera.fov_deg", value(rs.camera.fovDeg));
  // Motion (scene/motion.h): named only when the volume moves, so static renders keep their identity.
  if (rs.moves()) {
    add("camera.shutter", fmt::format("{} {}", rs.camera.shutter.x, rs.camera.shutter.y));
    std::string keys;
    for (const TransformKey& k : rs.transformKeys)
      keys += fmt::format("{}{}: {} / {} / {}", keys.empty() ? "" : "; ", k.time, value(k.translate), value(k.rotateDeg),
                          value(k.scale));
    add("volume.transform_keys", keys);
  }
  // Velocity blur: named only when its cells move lookups (a static render keeps its identity).
  if (rs.advects()) {
    if (!rs.moves()) add("camera.shutter", fmt::format("{} {}", rs.camera.shutter.x, rs.camera.shutter.y));
    add("volume.motion.velocity_grid", v.motion.grid.empty() ? "auto" : v.motion.grid);
    add("volume.motion.velocity_scale", value(v.motion.scale));
    add("volume.motion.fps", value(v.motion.fps));
    add("volume.motion.unit", v.motion.perFrame ? "frame" : "second");
    add("volume.motion.max_speed", value(v.motion.maxSpeed));
    add("volume.velocity_content", fmt::format("{:016x}", rs.velocity->contentHash()));
  }

  add("integrator.estimator", estimatorName(rs.estimator));
  if (rs.estimator == EMBER_ESTIMATOR_COMBINED) add("integrator.combined_weight", combinedWeightName(rs.combinedWeight));
  add("integrator.seed", value(rs.seed));
  add("integrator.sampler", samplerName(rs.sampler));
  if (rs.sampler == EMBER_SAMPLER_SOBOL) add("integrator.replicates", value(rs.replicates));
  // The mode the shaders run (auto resolved), and only where the residual form runs: what the image depends on.
  if (rs.estimator == EMBER_ESTIMATOR_COMBINED && rs.combinedWeight == EMBER_WEIGHT_RESIDUAL)
    add("integrator.residual_points", residualPointsName(resolvedResidualPoints(rs)));
  add("integrator.max_steps", value(rs.maxSteps));
  if (rs.scatters()) {
    add("integrator.technique", techniqueName(rs.technique));
    add("integrator.max_depth", value(rs.maxDepth));
    add("integrator.rr_depth", value(rs.rrDepth));
  }

  // The volume as the scene gives it (readable differences), then the content
  // the renderer uploads (a changed VDB, or anything the keys do not show).
  add("volume.albedo", value(rs.albedo));
  add("volume.phase_g", value(rs.phaseG));
  add("volume.filter", filterName(rs.filter));
  VolumeSpec shaped = v;
  shaped.storage = grid.storage;
  for (auto& [k, val] : brickShapingFields(shaped))
    if (k != "volume.albedo") add(k, val);  // named once, above
  {
    add("volume.content", fmt::format("{:016x}", grid.contentHash()));
  }

  add("environment.present", value(bool(rs.environment)));
  if (rs.environment) {
    if (env.file.empty()) add("environment.radiance", value(env.radiance));
    else add("environment.scale", value(env.scale)), add("environment.rotate_deg", value(env.rotateDeg));
    Hasher h;
    h.addValue(rs.environment->gpuInfo());
    h.add(rs.environment->texels);
    h.add(rs.environment->alias);
    add("environment.content", h.hex());
  }
  return id;
}

std::string RenderIdentity::serialise() const {
  std::string s;
  for (auto& [k, val] : fields) s += k + "=" + val + "\n";
  return s;
}

RenderIdentity RenderIdentity::parse(const std::string& text) {
  RenderIdentity id;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const size_t eq = line.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError(fmt::format("malformed render identity line \"{}\"", line));
    id.fields.emplace_back(line.substr(0, eq), line.substr(eq + 1));
  }
  return id;
}

const std::string* RenderIdentity::find(const std::string& name) const {
  for (auto& [k, val] : fields)
    if (k == name) return &val;
  return nullptr;
}

std::string describeDifferences(const RenderIdentity& saved, const RenderIdentity& now) {
  std::vector<std::string> parts;
  for (auto& [k, val] : now.fields) {
    const std::string* old = saved.find(k);
    if (!old) parts.push_back(fmt::format("{} {} (not in the saved render)", k, val));
    else if (*old != val) parts.push_back(fmt::format("{} {} (saved: {})", k, val, *old));
  }
  for (auto& [k, val] : saved.fields)
    if (!now.find(k)) parts.push_back(fmt::format("{} absent (saved: {})", k, val));
  std::string s;
  for (size_t i = 0; i < parts.size(); ++i) s += (i ? "; " : "") + parts[i];
  return s;
}

}  // namespace ember

#include "scene/scene.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <vector>

namespace ember {
namespace {

using nlohmann::json;

// A JSON object being read, with its dotted path for error messages; keys not
// read by the parser are reported as unknown (they are usually typos).
class Reader {
 public:
  Reader(const std::string& file, const json& j, std::string path) : file_(file), j_(j), path_(std::move(path)) {
    if (!j_.is_object()) fail(path_.empty() ? "the scene must be a JSON object" : path_ + " must be an object");
  }
  ~Reader() noexcept(false) {
    if (std::uncaught_exceptions()) return;
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!used_.count(it.key())) fail(fmt::format("unknown key {}", key(it.key())));
  }
  [[noreturn]] void fail(const std::string& msg) const { throw InputError(file_ + ": " + msg); }
  std::string key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  bool has(const std::string& k) const { return j_.contains(k); }
  const json& raw(const std::string& k) {
    used_.insert(k);
    return j_.at(k);
  }
  Reader object(const std::string& k) { return Reader(file_, raw(k), key(k)); }
  bool isArray(const std::string& k) const { return has(k) && j_.at(k).is_array(); }
  // Each object of array k, as a Reader named k[i].
  template <class F>
  void forEachObject(const std::string& k, F f) {
    const json& a = raw(k);
    for (size_t i = 0; i < a.size(); ++i) {
      Reader r(file_, a[i], fmt::format("{}[{}]", key(k), i));
      f(r, i);
    }
  }
  // [a, b] with lo <= a <= b <= hi.
  glm::vec2 interval(const std::string& k, glm::vec2 def, double lo, double hi) {
    if (!has(k)) return def;
    const json& v = raw(k);
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
      fail(fmt::format("{} must be an array of 2 numbers [open, close], got {}", key(k), v.dump()));
    const double a = v[0].get<double>(), b = v[1].get<double>();
    if (!std::isfinite(a) || !std::isfinite(b) || a < lo || b > hi || a > b)
      fail(fmt::format("{} = {}, must be [open, close] with {} <= open <= close <= {}", key(k), v.dump(), lo, hi));
    return glm::vec2(float(a), float(b));
  }

  double number(const std::string& k, double def, double lo, double hi) {
    if (!has(k)) return def;
    const json& v = raw(k);
    if (!v.is_number()) fail(fmt::format("{} must be a number, got {}", key(k), v.dump()));
    double x = v.get<double>();
    if (!std::isfinite(x) || x < lo || x > hi) fail(fmt::format("{} = {}, must lie in [{}, {}]", key(k), v.dump(), lo, hi));
    return x;
  }
  int64_t integer(const std::string& k, int64_t def) {
    if (!has(k)) return def;
    const json& v = raw(k);
    if (!v.is_number_integer() && !(v.is_number_float() && std::floor(v.get<double>()) == v.get<double>() &&
                                    std::fabs(v.get<double>()) < 9e15))
      fail(fmt::format("{} must be an integer, got {}", key(k), v.dump()));
    return v.is_number_integer() ? v.get<int64_t>() : int64_t(v.get<double>());
  }
  bool boolean(const std::string& k, bool def) {
    if (!has(k)) return def;
    const json& v = raw(k);
    if (!v.is_boolean()) fail(fmt::format("{} must be true or false, got {}", key(k), v.dump()));
    return v.get<bool>();
  }
  std::string string(const std::string& k, const std::string& def) {
    if (!has(k)) return def;
    const json& v = raw(k);
    if (!v.is_string()) fail(fmt::format("{} must be a string, got {}", key(k), v.dump()));
    return v.get<std::string>();
  }
  glm::vec3 vec3(const std::string& k, glm::vec3 def, double lo = -1e30, double hi = 1e30) {
    if (!has(k)) return def;
    const json& v = raw(k);
    if (v.is_number()) {  // a single number means all three components
      double x = v.get<double>();
      if (!std::isfinite(x) || x < lo || x > hi) fail(fmt::format("{} = {}, must lie in [{}, {}]", key(k), v.dump(), lo, hi));
      return glm::vec3(float(x));
    }
    if (!v.is_array() || v.size() != 3) fail(fmt::format("{} must be an array of 3 numbers, got {}", key(k), v.dump()));
    glm::vec3 r;
    for (int i = 0; i < 3; ++i) {
      if (!v[i].is_number()) fail(fmt::format("{} must be an array of 3 numbers, got {}", key(k), v.dump()));
      double x = v[i].get<double>();
      if (!std::isfinite(x) || x < lo || x > hi)
        fail(fmt::format("{}[{}] = {}, must lie in [{}, {}]", key(k), i, v[i].dump(), lo, hi));
      r[i] = float(x);
    }
    return r;
  }
  template <class F>
  uint32_t enumeration(const std::string& k, uint32_t def, F parse) {
    if (!has(k)) return def;
    try {
      return parse(key(k), string(k, ""));
    } catch (const InputError& e) {
      fail(e.what());
    }
  }

 private:
  const std::string& file_;
  const json& j_;
  std::string path_;
  std::set<std::string> used_;
};

}  // namespace

void checkFilmSize(const std::string& where, int64_t width, int64_t height) {
  // 16384^2 pixels of film state is 16 GiB: well past any device; reject before allocating.
  if (width < 1 || width > 16384) throw InputError(fmt::format("{}: film.width = {}, must lie in [1, 16384]", where, width));
  if (height < 1 || height > 16384) throw InputError(fmt::format("{}: film.height = {}, must lie in [1, 16384]", where, height));
  if (width * height > (int64_t(1) << 26))
    throw InputError(fmt::format("{}: film {}x{} has more than 2^26 pixels", where, width, height));
}

void overrideFilmSize(Scene& scene, const std::string& where, int64_t width, int64_t height) {
  if (width < 0 && height < 0) return;
  const int64_t w = width >= 0 ? width : scene.width, h = height >= 0 ? height : scene.height;
  checkFilmSize(where, w, h);
  scene.width = uint32_t(w);
  scene.height = uint32_t(h);
}

void checkSpp(const std::string& where, int64_t spp) {
  if (spp < 1 || spp > (int64_t(1) << 31))
    throw InputError(fmt::format("{}: integrator.spp = {}, must lie in [1, 2^31]", where, spp));
}

uint32_t parseEstimator(const std::string& where, const std::string& v) {
  if (v == "point") return EMBER_ESTIMATOR_POINT;
  if (v == "line") return EMBER_ESTIMATOR_LINE;
  if (v == "combined") return EMBER_ESTIMATOR_COMBINED;
  if (v == "exact") return EMBER_ESTIMATOR_EXACT;
  throw InputError(fmt::format("{} = \"{}\", must be one of point, line, combined, exact", where, v));
}

uint32_t parseCombinedWeight(const std::string& where, const std::string& v) {
  if (v == "majorant") return EMBER_WEIGHT_MAJORANT;
  if (v == "local") return EMBER_WEIGHT_LOCAL;
  if (v == "residual") return EMBER_WEIGHT_RESIDUAL;
  throw InputError(fmt::format("{} = \"{}\", must be one of majorant, local, residual", where, v));
}

uint32_t parseTechnique(const std::string& where, const std::string& v) {
  if (v == "pt") return EMBER_TECHNIQUE_PT;
  if (v == "nee") return EMBER_TECHNIQUE_NEE;
  if (v == "nee-rr") return EMBER_TECHNIQUE_NEE_RR;
  if (v == "fnee") return EMBER_TECHNIQUE_FNEE;
  if (v == "fnee-connected") return EMBER_TECHNIQUE_FNEE_CONNECTED;
  throw InputError(fmt::format("{} = \"{}\", must be one of pt, nee, nee-rr, fnee, fnee-connected", where, v));
}

uint32_t parseSampler(const std::string& where, const std::string& v) {
  if (v == "sobol") return EMBER_SAMPLER_SOBOL;
  if (v == "independent") return EMBER_SAMPLER_INDEPENDENT;
  throw InputError(fmt::format("{} = \"{}\", must be one of sobol, independent", where, v));
}
const char* samplerName(uint32_t s) { return s == EMBER_SAMPLER_INDEPENDENT ? "independent" : "sobol"; }

uint32_t parseResidualPoints(const std::string& where, const std::string& v) {
  if (v == "auto") return EMBER_RESIDUAL_POINTS_AUTO;
  if (v == "everywhere") return EMBER_RESIDUAL_POINTS_EVERYWHERE;
  if (v == "after_scattering") return EMBER_RESIDUAL_POINTS_AFTER_SCATTERING;
  if (v == "never") return EMBER_RESIDUAL_POINTS_NEVER;
  throw InputError(fmt::format("{} = \"{}\", must be one of auto, everywhere, after_scattering, never", where, v));
}
const char* residualPointsName(uint32_t r) {
  switch (r) {
    case EMBER_RESIDUAL_POINTS_EVERYWHERE: return "everywhere";
    case EMBER_RESIDUAL_POINTS_AFTER_SCATTERING: return "after_scattering";
    case EMBER_RESIDUAL_POINTS_NEVER: return "never";
    default: return "auto";
  }
}

uint32_t parseFilter(const std::string& where, const std::string& v) {
  if (v == "trilinear") return EMBER_FILTER_TRILINEAR;
  if (v == "nearest") return EMBER_FILTER_NEAREST;
  throw InputError(fmt::format("{} = \"{}\", must be one of trilinear, nearest", where, v));
}

uint32_t parseStorage(const std::string& where, const std::string& v) {
  if (v == "float") return EMBER_STORAGE_FLOAT;
  if (v == "u16") return EMBER_STORAGE_U16;
  if (v == "u8") return EMBER_STORAGE_U8;
  throw InputError(fmt::format("{} = \"{}\", must be one of float, u16, u8", where, v));
}

const char* techniqueName(uint32_t t) {
  switch (t) {
    case EMBER_TECHNIQUE_PT: return "pt";
    case EMBER_TECHNIQUE_NEE: return "nee";
    case EMBER_TECHNIQUE_NEE_RR: return "nee-rr";
    case EMBER_TECHNIQUE_FNEE: return "fnee";
    default: return "fnee-connected";
  }
}

const char* estimatorName(uint32_t e) {
  return e == EMBER_ESTIMATOR_POINT ? "point" : e == EMBER_ESTIMATOR_LINE ? "line" : e == EMBER_ESTIMATOR_EXACT ? "exact" : "combined";
}
const char* combinedWeightName(uint32_t w) {
  return w == EMBER_WEIGHT_MAJORANT ? "majorant" : w == EMBER_WEIGHT_LOCAL ? "local" : "residual";
}
const char* filterName(uint32_t f) { return f == EMBER_FILTER_NEAREST ? "nearest" : "trilinear"; }
const char* storageName(uint32_t s) {
  return s == EMBER_STORAGE_FLOAT ? "float" : s == EMBER_STORAGE_U16 ? "u16" : "u8";
}

// A tool's material block (`block`) replaces ember's material keys: both at once is refused.
static void refuseEmberMaterialKeys(Reader& v, const char* block, const char* itsKeys) {
  for (const char* k : {"density_grid", "sigma_t_scale", "albedo", "phase_g", "emission"})
    if (v.has(k))
      v.fail(fmt::format("volume.{} and volume.{} both describe the material; give one ({})", k, block, itsKeys));
}

// Blender's Principled Volume (Cycles 3.4, svm_node_principled_volume) as ember's
// material: sigma_s = density x color, sigma_a = density x max(1 - color, 0) x
// max(1 - sqrt(absorption_color), 0), so extinction = density x (color + that);
// emission = emission_strength x emission_color, plus the blackbody of
// T = temperature x max(temperature attribute, 0), neither weighted by density.
static void principledVolume(Reader& pv, VolumeSpec& vol) {
  const glm::vec3 color = pv.vec3("color", glm::vec3(0.5f), 0.0, 1e30);
  const std::string colorAttribute = pv.string("color_attribute", "");
  if (!colorAttribute.empty())
    pv.fail(fmt::format("volume.principled_volume.color_attribute = \"{}\": a per-voxel colour is not supported (ember's "
                        "albedo is one colour per volume); leave it empty",
                        colorAttribute));
  const float density = float(pv.number("density", 1.0, 0.0, 1e12));
  vol.densityGrid = pv.string("density_attribute", "density");
  if (vol.densityGrid.empty())
    pv.fail("volume.principled_volume.density_attribute is empty: ember needs a density grid (Cycles would fill the "
            "object's bounds with a constant density)");
  const glm::vec3 absorptionColor = pv.vec3("absorption_color", glm::vec3(0.0f), 0.0, 1e30);
  const glm::vec3 absorption =
      glm::max(glm::vec3(1.0f) - color, glm::vec3(0.0f)) * glm::max(glm::vec3(1.0f) - glm::sqrt(absorptionColor), glm::vec3(0.0f));
  const glm::vec3 extinction = color + absorption;  // per unit density
  const float extMax = std::max(extinction.x, std::max(extinction.y, extinction.z));
  const float extMin = std::min(extinction.x, std::min(extinction.y, extinction.z));
  if (extMax - extMin > 1e-6f * extMax)
    pv.fail(fmt::format("volume.principled_volume.color [{:g}, {:g}, {:g}] with absorption_color [{:g}, {:g}, {:g}] gives a "
                        "coloured extinction ({:.4g}, {:.4g}, {:.4g} per unit density); ember's extinction is one channel "
                        "(an absorption_color of black, or color and absorption_color grey, give one)",
                        color.x, color.y, color.z, absorptionColor.x, absorptionColor.y, absorptionColor.z, extinction.x,
                        extinction.y, extinction.z));
  vol.sigmaTScale = density * extMax;
  vol.albedo = extMax > 0.0f ? glm::clamp(color / extMax, glm::vec3(0.0f), glm::vec3(1.0f)) : glm::vec3(0.0f);
  vol.phaseG = float(pv.number("anisotropy", 0.0, -0.99, 0.99));

  const float strength = float(pv.number("emission_strength", 0.0, 0.0, 1e30));
  const std::string strengthAttribute = pv.string("emission_strength_attribute", "");
  const glm::vec3 emissionColor = pv.vec3("emission_color", glm::vec3(1.0f), 0.0, 1e30);
  const float blackbody = float(pv.number("blackbody_intensity", 0.0, 0.0, 1.0));
  const glm::vec3 tint = pv.vec3("blackbody_tint", glm::vec3(1.0f), 0.0, 1e30);
  const float temperature = float(pv.number("temperature", 1000.0, 0.0, 1e6));
  const std::string temperatureAttribute = pv.string("temperature_attribute", "temperature");
  const float cutoff = 1e-5f;  // Cycles' CLOSURE_WEIGHT_CUTOFF: weaker closures are skipped
  const bool emits = strength > cutoff && emissionColor != glm::vec3(0.0f), glows = blackbody > cutoff;
  if (emits && glows)
    pv.fail("volume.principled_volume has both emission_strength and blackbody_intensity: ember renders one emission "
            "term per volume (set one of them to 0)");
  EmissionSpec& em = vol.emission;
  if (emits) {
    if (strengthAttribute.empty())
      pv.fail("volume.principled_volume.emission_strength without emission_strength_attribute: a constant emission fills "
              "the object's bounds in Cycles; ember needs a grid (name the attribute that drives Emission Strength)");
    em.mode = EmissionMode::Grid;
    em.grid = strengthAttribute;
    em.scale = strength;
    em.color = emissionColor;
  } else if (glows) {
    if (temperatureAttribute.empty())
      pv.fail("volume.principled_volume.temperature_attribute is empty: a constant temperature fills the object's bounds "
              "in Cycles; ember needs a temperature grid");
    em.mode = EmissionMode::Blackbody;
    em.grid = temperatureAttribute;
    em.law = BlackbodyLaw::Cycles;
    em.temperatureScale = temperature;
    em.blackbodyIntensity = blackbody;
    em.tint = tint;
  }
  em.weighting = EmissionWeighting::None;
}

// pbrt-v4's "nanovdb" medium (media.cpp) as ember's: sigma_t = scale x (sigma_a + sigma_s)
// x density, albedo = sigma_s / (sigma_a + sigma_s); emission k_e = sigma_a x Lescale x
// its peak-normalised blackbody of T = (temperature - temperatureoffset) x
// temperaturescale where T > 100 K. temperaturecutoff is only temperatureoffset's
// default, as pbrt reads it.
static void pbrtMedium(Reader& pm, VolumeSpec& vol) {
  vol.densityGrid = pm.string("gridname", "density");
  if (vol.densityGrid.empty()) pm.fail("volume.pbrt_medium.gridname is empty");
  const glm::vec3 sa = pm.vec3("sigma_a", glm::vec3(1.0f), 0.0, 1e30), ss = pm.vec3("sigma_s", glm::vec3(1.0f), 0.0, 1e30);
  const float scale = float(pm.number("scale", 1.0, 0.0, 1e12));
  const glm::vec3 st = sa + ss;
  const float hi = std::max(st.x, std::max(st.y, st.z)), lo = std::min(st.x, std::min(st.y, st.z));
  if (hi - lo > 1e-6f * hi)
    pm.fail(fmt::format("volume.pbrt_medium.sigma_a + sigma_s = [{:g}, {:g}, {:g}] is coloured; ember's extinction is one "
                        "channel", st.x, st.y, st.z));
  vol.sigmaTScale = scale * hi;
  vol.albedo = hi > 0.0f ? ss / hi : glm::vec3(0.0f);
  vol.phaseG = float(pm.number("g", 0.0, -0.99, 0.99));
  EmissionSpec& em = vol.emission;
  em.mode = EmissionMode::Blackbody;
  em.grid = pm.string("temperaturename", "temperature");
  if (em.grid.empty()) pm.fail("volume.pbrt_medium.temperaturename is empty");
  em.law = BlackbodyLaw::Pbrt;
  em.scale = float(pm.number("Lescale", 1.0, 0.0, 1e30));
  const double cutoff = pm.number("temperaturecutoff", 0.0, -1e9, 1e9);
  em.temperatureOffset = float(pm.number("temperatureoffset", cutoff, -1e9, 1e9));
  em.temperatureScale = float(pm.number("temperaturescale", 1.0, 0.0, 1e9));
  em.temperatureMapping = TemperatureMapping::OffsetThenScale;
  em.temperatureCutoff = 100.0f;  // pbrt: no emission at or below 100 K, hard-coded
  em.weighting = EmissionWeighting::Absorption;
}

const char* conventionName(VolumeConvention c) {
  return c == VolumeConvention::Blender ? "blender" : c == VolumeConvention::Pbrt ? "pbrt" : "openvdb";
}

// Scene file keys (all optional unless marked required):
//
// camera.position [3]        world, default [0,0,5]
// camera.look_at  [3]        world, default [0,0,0]; must differ from position
// camera.up       [3]        default [0,1,0]; must not be parallel to the view direction
// camera.fov_deg  number     vertical field of view, (0, 180), default 35
// camera.projection string   "perspective" (default) | "orthographic"
// camera.ortho_height number orthographic view height in world units, > 0, default 2
// camera.shutter  [2]        [open, close] in frames (0 is the frame rendered), open <= close, default [0, 0]:
//                            each path draws one time uniformly in it and sees the volume there (motion blur;
//                            a film camera's 180-degree shutter is [-0.25, 0.25])
// film.width, film.height    integers in [1, 16384], default 256
// film.jitter    boolean    default true: primary rays jitter over the pixel (box filter); false: through pixel
//                            centres, so an exactly integrated (albedo 0) image has no noise at all
// volume.file     string     required; VDB path relative to the scene file
// volume.convention string   whose conventions (docs/design.md, "Conventions"): "openvdb" (default: voxel i at
//                            i x voxel size, ember's laws) | "blender" (Cycles 3.4: voxel i at (i + 0.5) x voxel size,
//                            Cycles' blackbody law, volume.principled_volume) | "pbrt" (pbrt-v4's emission defaults);
//                            volume.emission.convention is its older spelling ("ember" = "openvdb"), and must agree
// volume.voxel_placement number in [-1, 1]: voxel i's value sits at index i + this on every axis, every grid
//                            (default 0; 0.5 under "blender")
// volume.temperature_refine "auto" (default) | integer in [1, 4]: where the blackbody law applies to the
//                            interpolated temperature (Cycles'), the lattice is refined this many times per axis
//                            before the law is baked per voxel; auto picks the least that brings the estimated
//                            mapping error under 0.5% (docs/design.md, "Conventions")
// volume.principled_volume object  (convention "blender" only, instead of density_grid, sigma_t_scale, albedo,
//                            phase_g and emission) Blender's Principled Volume with Cycles' defaults: "color" [3]
//                            (0.5), "density" (1), "density_attribute" ("density"), "anisotropy" (0),
//                            "absorption_color" [3] (0), "emission_strength" (0), "emission_strength_attribute" (the
//                            grid an Attribute node feeds Emission Strength with; required when it is > 0),
//                            "emission_color" [3] (1), "blackbody_intensity" in [0, 1] (0), "blackbody_tint" [3] (1),
//                            "temperature" Kelvin (1000), "temperature_attribute" ("temperature"); "color_attribute"
//                            must be empty
// volume.pbrt_medium object  (convention "pbrt" only, instead of density_grid, sigma_t_scale, albedo, phase_g and
//                            emission) pbrt-v4's "nanovdb" medium parameters with its defaults: "gridname"
//                            ("density"), "temperaturename" ("temperature"), "scale" (1), "sigma_a" [3] (1), "sigma_s"
//                            [3] (1), "g" (0), "Lescale" (1), "temperatureoffset" (default temperaturecutoff, default
//                            0), "temperaturecutoff", "temperaturescale" (1)
// volume.density_grid string float grid name; default: "density", or the file's only scalar grid
//                            that no tool's name gives another role (volume/vdb/grid_names.h)
// volume.sigma_t_scale number sigma_t = density * this, 1/world unit, [0, 1e12], default 1
// volume.albedo   [3]|number in [0,1] per channel, default 0: sigma_s = albedo * sigma_t; > 0 turns scattering on
// volume.phase_g  number     Henyey-Greenstein asymmetry in [-0.99, 0.99], default 0 (isotropic)
// volume.emission object     {"grid", "scale" >= 0 (default 1), "color" [3] >= 0 (default 1)}: Le = grid*scale*color;
//                            or {"temperature_grid", "temperature_scale" (1), "temperature_offset" (0),
//                            "temperature_mapping" "scale_then_offset" (default: kelvin = grid * temperature_scale +
//                            temperature_offset) | "offset_then_scale" (kelvin = (grid - temperature_offset) *
//                            temperature_scale, pbrt-v4's), "temperature_cutoff" Kelvin >= 0 (default 0; pbrt-v4 uses
//                            100): colder voxels emit nothing, "reference_kelvin" (1500), "scale" (1)}: blackbody,
//                            Le = scale * B_rgb(T) / Y(B(reference_kelvin)), i.e. a voxel at reference_kelvin emits
//                            luminance `scale` per unit length;
//                            or {} naming neither grid: the file's "temperature" or "heat" grid as a blackbody,
//                            else its "flame" or "flames" grid (as Houdini, Blender and EmberGen name them), keys of
//                            both forms allowed;
//                            all with "weighting" "none" (default: k_e = Le, Cycles' Principled Volume) |
//                            "absorption" (k_e = sigma_a Le with sigma_a = sigma_t (1 - albedo), pbrt-v4's media):
//                            docs/design.md, "Emission conventions", says which tool does which;
//                            "convention": volume.convention's older spelling: "ember" (= "openvdb") | "blender"
//                            (Cycles' law, temperature_scale 1000: Cycles multiplies its Temperature, 1000 K, by the
//                            grid, whose values run about 0..2; no reference_kelvin) | "pbrt" (offset_then_scale,
//                            temperature_cutoff 100, weighting absorption) sets those defaults
// volume.filter   string     "trilinear" (default) | "nearest"
// volume.storage  string     "float" (default) | "u16" | "u8": per-brick quantisation of voxel values
// volume.level_set string    what a level-set grid (signed distance, as Houdini's and Blender's SDFs) becomes:
//                            "refuse" (default: an error) | "fog" (OpenVDB sdfToFogVolume: 1 inside, 0 outside,
//                            a linear ramp across the inner narrow band)
// volume.transform object    {"scale" number|[3] > 0, "rotate_deg" [3] (x, then y, then z), "translate" [3]},
//                            applied after the VDB's own index-to-world transform;
//                  or [keys]  transform blur: objects of the same keys plus "time" (frames, increasing), at most
//                            EMBER_MOTION_MAX_KEYS; translate and the three angles are interpolated linearly
//                            between keys (so a pair of keys may spin past half a turn) and held outside them;
//                            scale must be the same in every key (rigid motion)
// volume.motion   object     velocity (Eulerian) blur while camera.shutter is open (volume/motion/velocity_cells.h):
//                            {"velocity_grid" string (default: the file's vel, velocity or v, a vec3 grid or split
//                            _x/_y/_z or .x/.y/.z floats; "none": no velocity blur), "velocity_scale" number
//                            (default 1), "fps" number > 0 (default 24), "unit" "second" (default: world units per
//                            second) | "frame", "max_speed" number >= 0 (world units per unit after the scale;
//                            faster voxels are clamped to it; default 0: no clamp)}
// environment     object     light seen by rays that leave the volume; exactly one of:
//   .radiance     [3]|number >= 0: constant radiance from every direction
//   .file         string     lat-long (equirectangular) RGB image, e.g. EXR or HDR, relative to the scene
//                            file; +y up, the image centre looks along -z, row 0 straight up
//                            (shaders/shared/environment_mapping.h); importance sampled by texel power
//   .scale        [3]|number >= 0, default 1: multiplies the map's radiance (file only)
//   .rotate_deg   [3]        rotation of the map into the world: x, then y, then z (file only)
// integrator.estimator string "point" | "line" | "combined" (default) | "exact" (non-scattering volumes only)
// integrator.exact boolean   default true: a volume that does not scatter (albedo 0) is integrated exactly
//                            along each camera ray (closed form per voxel for nearest filtering, quadrature
//                            for trilinear; lib/exact.glsl) instead of by the stochastic estimator; false
//                            keeps the stochastic estimator
// integrator.combined_weight string "majorant" | "local" | "residual" (default): u(s) of the combined
//                            estimator, or its residual (control-variate) form with g = L~ (estimators.md)
// integrator.residual_points string "auto" (default) | "everywhere" | "after_scattering" | "never": segments on
//                            which the residual form integrates each brick's k_e - sigma_t g by an antithetic pair
//                            of points (unbiased, two lookups) instead of exactly over every lattice cell; after_
//                            scattering keeps the camera segment exact; auto: everywhere where some albedo channel
//                            is >= 0.25, else after_scattering (docs/performance.md)
// integrator.technique string "pt" (default: phase sampling only) | "nee" (+ emission sampling, ratio-tracked
//                            transmittance, MIS) | "nee-rr" (same, delta-tracked 0/1 transmittance) | "fnee"
//                            (forward NEE: direction from the emission distribution, emission integrated along a
//                            delta-tracked segment by the chosen estimator, MIS) | "fnee-connected" (one ray per vertex:
//                            direction from the mixture 0.5 p_ph + 0.5 p_e, whose segment also continues the path);
//                            matters only when the volume scatters
// integrator.max_depth integer >= 1 or -1, default 16: scattering events per path; -1: unbounded (paths end
//                            by escaping or Russian roulette; bounces run until none is alive)
// integrator.rr_depth integer >= 1, default 5: Russian roulette from this many scattering events on
//                            (survival = the path's throughput, at most 1)
// integrator.spp  integer [1, 2^31], default 64
// integrator.seed integer [0, 2^32), default 1
// integrator.sampler string "sobol" (default: every fixed decision of a path from its own scrambled Sobol
//                 pair, shared/path_sequence.h) | "independent" (plain Monte Carlo, for comparisons)
// integrator.replicates integer 1 or 2, default 2: independent randomisations of the sobol sequence,
//                 sample i from replicate i mod 2; their spread is the error estimate --target-error and
//                 --adaptive use (analysis/replicate_error.h). 1: one sequence (no error estimate)
Scene loadScene(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(file + ": scene file not found");
  if (std::filesystem::is_directory(path, ec)) throw InputError(file + ": is a directory, not a scene file");
  std::ifstream in(path);
  if (!in) throw InputError(file + ": cannot open the scene file");
  std::stringstream ss;
  ss << in.rdbuf();
  json j;
  try {
    j = json::parse(ss.str());
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    auto pos = what.find("parse error");
    throw InputError(file + ": malformed JSON: " + (pos == std::string::npos ? what : what.substr(pos)));
  }

  Scene scene;
  scene.path = path;
  Reader root(file, j, "");

  if (root.has("camera")) {
    Reader c = root.object("camera");
    CameraSpec& cam = scene.camera;
    cam.position = c.vec3("position", cam.position);
    cam.lookAt = c.vec3("look_at", cam.lookAt);
    cam.up = c.vec3("up", cam.up);
    cam.fovDeg = float(c.number("fov_deg", cam.fovDeg, 1e-3, 179.0));
    std::string proj = c.string("projection", "perspective");
    if (proj == "perspective") cam.projection = EMBER_PROJECTION_PERSPECTIVE;
    else if (proj == "orthographic") cam.projection = EMBER_PROJECTION_ORTHOGRAPHIC;
    else c.fail(fmt::format("camera.projection = \"{}\", must be one of perspective, orthographic", proj));
    cam.orthoHeight = float(c.number("ortho_height", cam.orthoHeight, 1e-6, 1e9));
    cam.shutter = c.interval("shutter", cam.shutter, -1e6, 1e6);
    glm::vec3 fwd = cam.lookAt - cam.position;
    if (glm::length(fwd) < 1e-12f) c.fail("camera.look_at equals camera.position");
    if (glm::length(cam.up) < 1e-12f || glm::length(glm::cross(glm::normalize(fwd), glm::normalize(cam.up))) < 1e-6f)
      c.fail("camera.up is zero or parallel to the view direction");
  }

  if (root.has("film")) {
    Reader f = root.object("film");
    int64_t w = f.integer("width", scene.width), h = f.integer("height", scene.height);
    checkFilmSize(file, w, h);
    scene.width = uint32_t(w);
    scene.height = uint32_t(h);
    scene.pixelJitter = f.boolean("jitter", scene.pixelJitter);
  }

  if (!root.has("volume")) root.fail("volume is required");
  {
    Reader v = root.object("volume");
    VolumeSpec& vol = scene.volume;
    if (!v.has("file")) v.fail("volume.file is required");
    std::string f = v.string("file", "");
    if (f.empty()) v.fail("volume.file is empty");
    vol.file = std::filesystem::path(f).is_absolute() ? std::filesystem::path(f) : path.parent_path() / f;
    vol.sceneFile = path;
    // Whose conventions (docs/design.md, "Conventions"): volume.convention, or its
    // older spelling volume.emission.convention (ember = openvdb); the two must agree.
    std::string convention = v.string("convention", "");
    if (v.has("emission") && v.raw("emission").is_object() && v.raw("emission").contains("convention")) {
      const json& c = v.raw("emission").at("convention");
      if (!c.is_string()) v.fail(fmt::format("volume.emission.convention must be a string, got {}", c.dump()));
      std::string ec = c.get<std::string>();
      if (ec == "ember") ec = "openvdb";
      if (!convention.empty() && ec != convention)
        v.fail(fmt::format("volume.emission.convention = \"{}\" differs from volume.convention = \"{}\" (give one: "
                           "volume.convention)", c.get<std::string>(), convention));
      convention = ec;
    }
    if (convention.empty()) convention = "openvdb";
    if (convention == "openvdb") vol.convention = VolumeConvention::OpenVdb;
    else if (convention == "blender") vol.convention = VolumeConvention::Blender;
    else if (convention == "pbrt") vol.convention = VolumeConvention::Pbrt;
    else v.fail(fmt::format("volume.convention = \"{}\", must be one of openvdb, blender, pbrt", convention));
    const bool blender = vol.convention == VolumeConvention::Blender;
    // Cycles 3.4 samples voxel i at (i + 0.5) x voxel size (measured: docs/design.md).
    vol.voxelPlacement = v.number("voxel_placement", blender ? 0.5 : 0.0, -1.0, 1.0);
    if (v.has("temperature_refine")) {
      const json& r = v.raw("temperature_refine");
      if (r.is_string() && r.get<std::string>() == "auto") vol.temperatureRefine = 0;
      else if (r.is_number_integer() && r.get<int64_t>() >= 1 && r.get<int64_t>() <= 4) vol.temperatureRefine = int(r.get<int64_t>());
      else v.fail(fmt::format("volume.temperature_refine = {}, must be \"auto\" or an integer in [1, 4]", r.dump()));
    }

    if (v.has("principled_volume")) {
      if (!blender) v.fail(fmt::format("volume.principled_volume needs volume.convention \"blender\" (the convention is \"{}\")",
                                       convention));
      refuseEmberMaterialKeys(v, "principled_volume",
                              "the Principled Volume's keys: density, density_attribute, color, absorption_color, "
                              "anisotropy, emission_strength, emission_color, blackbody_intensity, blackbody_tint, "
                              "temperature, temperature_attribute");
      Reader pv = v.object("principled_volume");
      principledVolume(pv, vol);
    }
    if (v.has("pbrt_medium")) {
      if (vol.convention != VolumeConvention::Pbrt)
        v.fail(fmt::format("volume.pbrt_medium needs volume.convention \"pbrt\" (the convention is \"{}\")", convention));
      refuseEmberMaterialKeys(v, "pbrt_medium",
                              "pbrt-v4's nanovdb parameters: gridname, temperaturename, scale, sigma_a, sigma_s, g, "
                              "Lescale, temperatureoffset, temperaturecutoff, temperaturescale");
      Reader pm = v.object("pbrt_medium");
      pbrtMedium(pm, vol);
    }
    vol.densityGrid = v.string("density_grid", vol.densityGrid);
    if (v.has("density_grid") && vol.densityGrid.empty()) v.fail("volume.density_grid is empty (leave it out to pick \"density\")");
    vol.sigmaTScale = float(v.number("sigma_t_scale", vol.sigmaTScale, 0.0, 1e12));
    vol.albedo = v.vec3("albedo", vol.albedo, 0.0, 1.0);
    vol.phaseG = float(v.number("phase_g", vol.phaseG, -0.99, 0.99));
    if (v.has("emission")) {
      Reader e = v.object("emission");
      EmissionSpec& em = vol.emission;
      bool grid = e.has("grid"), temp = e.has("temperature_grid");
      if (grid && temp) e.fail("volume.emission names both grid and temperature_grid; it takes one");
      em.scale = float(e.number("scale", em.scale, 0.0, 1e30));
      e.string("convention", "");  // read above
      // A tool's conventions: the defaults of the keys below (explicit keys still win).
      std::string weightingDefault = "none", mappingDefault = "scale_then_offset";
      if (blender) {
        // Cycles' Principled Volume with Blackbody Intensity 1: T = Temperature (1000 K by
        // default) x the temperature attribute, Cycles' law; emission not weighted by density.
        em.temperatureScale = 1000.0f;
        em.law = BlackbodyLaw::Cycles;
      } else if (vol.convention == VolumeConvention::Pbrt) {
        // pbrt-v4's media: (grid - temperatureoffset) * temperaturescale, nothing at or below 100 K,
        // its peak-normalised blackbody times `scale` (Lescale), Le scaled by sigma_a.
        mappingDefault = "offset_then_scale";
        em.temperatureCutoff = 100.0f;
        weightingDefault = "absorption";
        em.law = BlackbodyLaw::Pbrt;
      }
      std::string weighting = e.string("weighting", weightingDefault);
      if (weighting == "none") em.weighting = EmissionWeighting::None;
      else if (weighting == "absorption") em.weighting = EmissionWeighting::Absorption;
      else e.fail(fmt::format("volume.emission.weighting = \"{}\", must be one of none, absorption", weighting));
      // Neither grid named: Auto, resolved against the file (temperature, then flame);
      // the keys of both modes are read then.
      em.mode = grid ? EmissionMode::Grid : temp ? EmissionMode::Blackbody : EmissionMode::Auto;
      if (em.mode != EmissionMode::Blackbody) {
        em.grid = e.string("grid", "");
        em.color = e.vec3("color", em.color, 0.0, 1e30);
      }
      if (em.mode != EmissionMode::Grid) {
        if (temp) em.grid = e.string("temperature_grid", "");
        em.temperatureScale = float(e.number("temperature_scale", em.temperatureScale, 0.0, 1e9));
        em.temperatureOffset = float(e.number("temperature_offset", em.temperatureOffset, -1e9, 1e9));
        if (em.law != BlackbodyLaw::Ember && e.has("reference_kelvin"))
          e.fail(fmt::format("volume.emission.reference_kelvin normalises ember's blackbody; under convention \"{}\" the law "
                             "is {}'s (scale multiplies it)", convention, blender ? "Cycles" : "pbrt"));
        em.referenceKelvin = float(e.number("reference_kelvin", em.referenceKelvin, 100.0, 1e6));
        em.temperatureCutoff = float(e.number("temperature_cutoff", em.temperatureCutoff, 0.0, 1e6));
        std::string mapping = e.string("temperature_mapping", mappingDefault);
        if (mapping == "scale_then_offset") em.temperatureMapping = TemperatureMapping::ScaleThenOffset;
        else if (mapping == "offset_then_scale") em.temperatureMapping = TemperatureMapping::OffsetThenScale;
        else
          e.fail(fmt::format("volume.emission.temperature_mapping = \"{}\", must be one of scale_then_offset, offset_then_scale",
                             mapping));
      }
      if (em.mode != EmissionMode::Auto && em.grid.empty()) e.fail("volume.emission grid name is empty");
    }
    vol.filter = v.enumeration("filter", vol.filter, parseFilter);
    vol.storage = v.enumeration("storage", vol.storage, parseStorage);
    const std::string levelSet = v.string("level_set", "refuse");
    if (levelSet == "refuse") vol.levelSet = LevelSetMode::Refuse;
    else if (levelSet == "fog") vol.levelSet = LevelSetMode::Fog;
    else v.fail(fmt::format("volume.level_set = \"{}\", must be one of refuse, fog", levelSet));
    auto readKey = [](Reader& t, bool keyed) {
      TransformKey k;
      if (keyed) k.time = float(t.number("time", 0.0, -1e6, 1e6));
      k.scale = t.vec3("scale", glm::vec3(1), 1e-9, 1e9);
      k.rotateDeg = t.vec3("rotate_deg", glm::vec3(0), -1e6, 1e6);
      k.translate = t.vec3("translate", glm::vec3(0));
      return k;
    };
    if (v.isArray("transform")) {
      std::vector<TransformKey>& keys = vol.transformKeys;
      v.forEachObject("transform", [&](Reader& t, size_t i) {
        if (!t.has("time")) t.fail(fmt::format("volume.transform[{}].time is required in a keyed transform", i));
        keys.push_back(readKey(t, true));
        if (i > 0 && !(keys[i].time > keys[i - 1].time))
          t.fail(fmt::format("volume.transform[{}].time = {}, must be greater than the key before's {}", i, keys[i].time,
                             keys[i - 1].time));
        if (i > 0 && keys[i].scale != keys[0].scale)
          t.fail(fmt::format("volume.transform[{}].scale differs from key 0's: keys move and rotate a volume, they do not "
                             "scale it", i));
      });
      if (keys.empty()) v.fail("volume.transform is an empty array: give one key or more, or an object");
      if (keys.size() > EMBER_MOTION_MAX_KEYS)
        v.fail(fmt::format("volume.transform has {} keys, at most {} are supported", keys.size(), EMBER_MOTION_MAX_KEYS));
    } else if (v.has("transform")) {
      Reader t = v.object("transform");
      vol.transformKeys.push_back(readKey(t, false));
    }
    if (v.has("motion")) {
      Reader m = v.object("motion");
      VelocitySpec& ms = vol.motion;
      ms.grid = m.string("velocity_grid", "");
      if (m.has("velocity_grid") && ms.grid.empty()) m.fail("volume.motion.velocity_grid is empty: name a grid, or \"none\"");
      ms.scale = float(m.number("velocity_scale", 1.0, -1e6, 1e6));
      ms.fps = float(m.number("fps", 24.0, 1e-6, 1e6));
      const std::string unit = m.string("unit", "second");
      if (unit == "second") ms.perFrame = false;
      else if (unit == "frame") ms.perFrame = true;
      else m.fail(fmt::format("volume.motion.unit = \"{}\", must be one of second, frame", unit));
      ms.maxSpeed = float(m.number("max_speed", 0.0, 0.0, 1e30));
    }
  }
  // The volume where the shutter opens: what bricks are built at (motion moves
  // it from there per path). Without keys the identity.
  if (!scene.volume.transformKeys.empty())
    scene.volume.worldFromVdbWorld = transformMatrix(transformAt(scene.volume.transformKeys, scene.camera.shutter.x));

  if (root.has("environment")) {
    Reader e = root.object("environment");
    EnvironmentSpec& env = scene.environment;
    bool file = e.has("file"), constant = e.has("radiance");
    if (file == constant) e.fail("environment needs exactly one of radiance, file");
    env.present = true;
    if (constant) {
      env.radiance = e.vec3("radiance", glm::vec3(0.0f), 0.0, 1e30);
      if (e.has("scale") || e.has("rotate_deg")) e.fail("environment.scale and rotate_deg apply to a file only");
    } else {
      std::string f = e.string("file", "");
      if (f.empty()) e.fail("environment.file is empty");
      env.file = std::filesystem::path(f).is_absolute() ? std::filesystem::path(f) : path.parent_path() / f;
      env.scale = e.vec3("scale", env.scale, 0.0, 1e30);
      env.rotateDeg = e.vec3("rotate_deg", env.rotateDeg, -1e4, 1e4);
    }
  }

  if (root.has("integrator")) {
    Reader g = root.object("integrator");
    IntegratorSpec& in = scene.integrator;
    in.estimator = g.enumeration("estimator", in.estimator, parseEstimator);
    in.combinedWeight = g.enumeration("combined_weight", in.combinedWeight, parseCombinedWeight);
    in.exact = g.boolean("exact", in.exact);
    in.technique = g.enumeration("technique", in.technique, parseTechnique);
    in.sampler = g.enumeration("sampler", in.sampler, parseSampler);
    in.residualPoints = g.enumeration("residual_points", in.residualPoints, parseResidualPoints);
    const int64_t replicates = g.integer("replicates", in.replicates);
    if (replicates != 1 && replicates != int64_t(EMBER_REPLICATES))
      g.fail(fmt::format("integrator.replicates = {}, must be 1 or {}", replicates, EMBER_REPLICATES));
    in.replicates = uint32_t(replicates);
    int64_t depth = g.integer("max_depth", in.maxDepth);
    if (depth != -1 && (depth < 1 || depth >= int64_t(kUnboundedDepth)))
      g.fail(fmt::format("integrator.max_depth = {}, must be -1 (unbounded) or lie in [1, 2^32 - 1)", depth));
    in.maxDepth = depth == -1 ? kUnboundedDepth : uint32_t(depth);
    int64_t rr = g.integer("rr_depth", in.rrDepth);
    if (rr < 1 || rr > int64_t(0xFFFFFFFF)) g.fail(fmt::format("integrator.rr_depth = {}, must lie in [1, 2^32)", rr));
    in.rrDepth = uint32_t(rr);
    int64_t spp = g.integer("spp", in.spp);
    checkSpp(file, spp);
    in.spp = uint32_t(spp);
    int64_t seed = g.integer("seed", in.seed);
    if (seed < 0 || seed > int64_t(0xFFFFFFFF)) g.fail(fmt::format("integrator.seed = {}, must lie in [0, 2^32)", seed));
    in.seed = uint32_t(seed);
  }
  if (scene.integrator.estimator == EMBER_ESTIMATOR_EXACT && scene.volume.scatters())
    throw InputError(file + ": integrator.estimator = \"exact\" needs a volume that does not scatter (volume.albedo 0)");
  return scene;
}

}  // namespace ember

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "scene/scene.h"

using namespace ember;

namespace {

// ctest runs each test in its own process, two at a time: a folder per process keeps one
// test's s.json from being overwritten by another's between writing and reading it.
std::filesystem::path writeScene(const std::string& name, const std::string& text) {
  auto dir = std::filesystem::temp_directory_path() / ("ember_scene_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  auto p = dir / name;
  std::ofstream(p) << text;
  return p;
}

std::string errorOf(const std::string& text) {
  try {
    loadScene(writeScene("s.json", text));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Scene, ParsesContractKeysAndResolvesTheVolumePath) {
  Scene s = loadScene(writeScene("ok.json", R"({
    "camera": {"position": [1,2,3], "look_at": [0,0,0], "up": [0,1,0], "fov_deg": 40},
    "film": {"width": 32, "height": 16},
    "volume": {"file": "v.vdb", "density_grid": "d", "sigma_t_scale": 10, "albedo": [0.8,0.8,0.8],
               "emission": {"grid": "e", "scale": 2, "color": [1,0.5,0.25]}, "filter": "nearest", "storage": "u8"},
    "integrator": {"estimator": "line", "technique": "pt", "max_depth": 16, "spp": 8, "seed": 3}})"));
  EXPECT_EQ(s.width, 32u);
  EXPECT_EQ(s.height, 16u);
  EXPECT_EQ(s.volume.file.filename(), "v.vdb");
  EXPECT_TRUE(s.volume.file.is_absolute() || s.volume.file.parent_path() == s.path.parent_path());
  EXPECT_EQ(s.volume.filter, uint32_t(EMBER_FILTER_NEAREST));
  EXPECT_EQ(s.volume.storage, uint32_t(EMBER_STORAGE_U8));
  EXPECT_EQ(s.volume.emission.mode, EmissionMode::Grid);
  EXPECT_EQ(s.volume.emission.color, glm::vec3(1, 0.5, 0.25));
  EXPECT_EQ(s.integrator.estimator, uint32_t(EMBER_ESTIMATOR_LINE));
  EXPECT_EQ(s.integrator.spp, 8u);
  EXPECT_EQ(s.integrator.seed, 3u);
}

TEST(Scene, ParsesEnvironmentMapKeys) {
  Scene s = loadScene(writeScene("env.json", R"({"volume": {"file": "v.vdb"},
    "environment": {"file": "maps/sky.exr", "scale": [2, 1, 0.5], "rotate_deg": [0, 90, 0]}})"));
  EXPECT_TRUE(s.environment.present);
  EXPECT_EQ(s.environment.file.filename(), "sky.exr");
  EXPECT_EQ(s.environment.file.parent_path().filename(), "maps");
  EXPECT_EQ(s.environment.scale, glm::vec3(2, 1, 0.5));
  EXPECT_EQ(s.environment.rotateDeg, glm::vec3(0, 90, 0));
  Scene c = loadScene(writeScene("envc.json", R"({"volume": {"file": "v.vdb"}, "environment": {"radiance": 0.5}})"));
  EXPECT_TRUE(c.environment.present);
  EXPECT_TRUE(c.environment.file.empty());
  EXPECT_EQ(c.environment.radiance, glm::vec3(0.5f));
}

TEST(Scene, ParsesEmissionConventions) {
  auto dir = std::filesystem::temp_directory_path() / "ember_scene_conventions";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "s.json") << R"({"volume": {"file": "v.vdb", "emission": {"temperature_grid": "t",
      "temperature_mapping": "offset_then_scale", "temperature_cutoff": 100, "weighting": "absorption"}}})";
  Scene s = loadScene(dir / "s.json");
  EXPECT_EQ(s.volume.emission.weighting, EmissionWeighting::Absorption);
  EXPECT_EQ(s.volume.emission.temperatureMapping, TemperatureMapping::OffsetThenScale);
  EXPECT_EQ(s.volume.emission.temperatureCutoff, 100.0f);
  std::ofstream(dir / "d.json") << R"({"volume": {"file": "v.vdb", "emission": {"grid": "e"}}})";
  EXPECT_EQ(loadScene(dir / "d.json").volume.emission.weighting, EmissionWeighting::None);  // the default stays
}

TEST(Scene, ResidualPointsKeyAndItsError) {
  EXPECT_EQ(loadScene(writeScene("rp.json", R"({"volume": {"file": "v.vdb"}})")).integrator.residualPoints,
            uint32_t(EMBER_RESIDUAL_POINTS_AUTO));
  for (auto [name, mode] : {std::pair{"never", EMBER_RESIDUAL_POINTS_NEVER}, {"everywhere", EMBER_RESIDUAL_POINTS_EVERYWHERE},
                            {"after_scattering", EMBER_RESIDUAL_POINTS_AFTER_SCATTERING}}) {
    Scene s = loadScene(writeScene("rp.json", std::string(R"({"volume": {"file": "v.vdb"}, "integrator": {"residual_points": ")") +
                                                  name + "\"}}"));
    EXPECT_EQ(s.integrator.residualPoints, mode) << name;
    EXPECT_EQ(residualPointsName(mode), std::string(name));
  }
  EXPECT_NE(errorOf(R"({"volume": {"file": "v.vdb"}, "integrator": {"residual_points": "some"}})")
                .find("integrator.residual_points = \"some\", must be one of auto, everywhere, after_scattering, never"),
            std::string::npos);
}

TEST(Scene, ReplicatesKeyAndItsError) {
  EXPECT_EQ(loadScene(writeScene("rep.json", R"({"volume": {"file": "v.vdb"}})")).integrator.replicates, EMBER_REPLICATES);
  EXPECT_EQ(loadScene(writeScene("rep.json", R"({"volume": {"file": "v.vdb"}, "integrator": {"replicates": 1}})"))
                .integrator.replicates,
            1u);
  EXPECT_NE(errorOf(R"({"volume": {"file": "v.vdb"}, "integrator": {"replicates": 3}})")
                .find("integrator.replicates = 3, must be 1 or 2"),
            std::string::npos);
}

TEST(Scene, MaxDepthMinusOneIsUnbounded) {
  EXPECT_EQ(loadScene(writeScene("deep.json", R"({"volume": {"file": "v.vdb"}, "integrator": {"max_depth": -1}})"))
                .integrator.maxDepth,
            kUnboundedDepth);
  EXPECT_EQ(loadScene(writeScene("deep2.json", R"({"volume": {"file": "v.vdb"}, "integrator": {"max_depth": 5000}})"))
                .integrator.maxDepth,
            5000u) << "no cap at 1024 any more";
  EXPECT_EQ(loadScene(writeScene("rr.json", R"({"volume": {"file": "v.vdb"}, "integrator": {"rr_depth": 9}})"))
                .integrator.rrDepth,
            9u);
  EXPECT_EQ(loadScene(writeScene("rr5.json", R"({"volume": {"file": "v.vdb"}})")).integrator.rrDepth, 5u)
      << "roulette from depth 5 by default (docs/design.md)";
  // A volume.emission naming no grid leaves the choice to the file (volume/vdb/grid_names.h).
  Scene a = loadScene(writeScene("auto.json", R"({"volume": {"file": "v.vdb", "emission": {"convention": "blender"}}})"));
  EXPECT_EQ(a.volume.emission.mode, EmissionMode::Auto);
  EXPECT_EQ(a.volume.emission.temperatureScale, 1000.0f);
  EXPECT_TRUE(a.volume.densityGrid.empty());
}

TEST(Scene, ErrorsNameTheFileAndTheField) {
  struct Case { const char* json; const char* field; };
  const Case cases[] = {
      {R"({"volume": {"file": "v.vdb"}, "film": {"width": 0}})", "film.width"},
      {R"({"volume": {"file": "v.vdb"}, "film": {"height": 100000}})", "film.height"},
      {R"({"volume": {"file": "v.vdb"}, "integrator": {"spp": 0}})", "integrator.spp"},
      {R"({"volume": {"file": "v.vdb"}, "integrator": {"max_depth": 0}})", "integrator.max_depth"},
      {R"({"volume": {"file": "v.vdb"}, "integrator": {"max_depth": -2}})", "integrator.max_depth"},
      {R"({"volume": {"file": "v.vdb"}, "integrator": {"rr_depth": 0}})", "integrator.rr_depth"},
      {R"({"volume": {"file": "v.vdb", "density_grid": ""}})", "volume.density_grid"},
      {R"({"volume": {"file": "v.vdb", "emission": {"grid": "e", "temperature_grid": "t"}}})", "volume.emission"},
      {R"({"volume": {"file": "v.vdb"}, "integrator": {"estimator": "pointy"}})", "integrator.estimator"},
      {R"({"volume": {"file": "v.vdb", "filter": "cubic"}})", "volume.filter"},
      {R"({"volume": {"file": "v.vdb", "storage": "u4"}})", "volume.storage"},
      {R"({"volume": {"file": "v.vdb", "sigma_t_scale": -1}})", "volume.sigma_t_scale"},
      {R"({"volume": {"file": "v.vdb", "albedo": [1, 2]}})", "volume.albedo"},
      {R"({"volume": {"file": "v.vdb", "emission": {"grid": "e", "scale": "x"}}})", "volume.emission.scale"},
      {R"({"volume": {"file": "v.vdb", "emission": {"grid": "e", "weighting": "density"}}})", "volume.emission.weighting"},
      {R"({"volume": {"file": "v.vdb", "emission": {"temperature_grid": "t", "temperature_mapping": "pbrt"}}})",
       "volume.emission.temperature_mapping"},
      {R"({"volume": {"file": "v.vdb", "emission": {"temperature_grid": "t", "temperature_cutoff": -1}}})",
       "volume.emission.temperature_cutoff"},
      {R"({"volume": {"file": "v.vdb"}, "camera": {"fov_deg": 0}})", "camera.fov_deg"},
      {R"({"volume": {"file": "v.vdb"}, "camera": {"position": [0,0,0], "look_at": [0,0,0]}})", "camera.look_at"},
      {R"({"volume": {"file": "v.vdb"}, "cmaera": {}})", "cmaera"},
      {R"({"film": {}})", "volume"},
      {R"({"volume": {"file": "v.vdb"}, "integrator": {"technique": "bdpt"}})", "integrator.technique"},
      {R"({"volume": {"file": "v.vdb"}, "environment": {}})", "environment"},
      {R"({"volume": {"file": "v.vdb"}, "integrator": {"exact": 1}})", "integrator.exact"},
      {R"({"volume": {"file": "v.vdb", "albedo": 0.5}, "integrator": {"estimator": "exact"}})", "integrator.estimator"},
      {R"({"volume": {"file": "v.vdb"}, "environment": {"radiance": 1, "rotate_deg": [0, 1, 0]}})", "environment.scale"},
      {R"({"volume": {"file": "v.vdb"}, "environment": {"file": "s.exr", "rotate_deg": [0, 1]}})", "environment.rotate_deg"},
  };
  for (const Case& c : cases) {
    std::string m = errorOf(c.json);
    EXPECT_NE(m.find("s.json"), std::string::npos) << c.json << " -> " << m;
    EXPECT_NE(m.find(c.field), std::string::npos) << c.json << " -> " << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  EXPECT_NE(errorOf("{\"volume\": ").find("malformed JSON"), std::string::npos);
  EXPECT_THROW(loadScene("/nonexistent/scene.json"), InputError);
}

TEST(Scene, TransformKeysAndShutter) {
  // One key in an array, or the object form: the same transform, bit for bit.
  Scene object = loadScene(writeScene("tro.json", R"({"volume": {"file": "v.vdb",
    "transform": {"translate": [1, 2, 3], "rotate_deg": [10, 20, 30], "scale": 2}}})"));
  Scene oneKey = loadScene(writeScene("tr1.json", R"({"volume": {"file": "v.vdb",
    "transform": [{"time": 0, "translate": [1, 2, 3], "rotate_deg": [10, 20, 30], "scale": 2}]}})"));
  EXPECT_EQ(object.volume.worldFromVdbWorld, oneKey.volume.worldFromVdbWorld);
  EXPECT_NE(object.volume.worldFromVdbWorld, glm::mat4(1.0f));
  // Keys: the bricks are built where the shutter opens; angles interpolate linearly.
  Scene keyed = loadScene(writeScene("trk.json", R"({"camera": {"shutter": [-0.5, 0.5]}, "volume": {"file": "v.vdb",
    "transform": [{"time": -1, "translate": [0, 0, 0]}, {"time": 1, "translate": [4, 0, 0], "rotate_deg": [0, 400, 0]}]}})"));
  EXPECT_EQ(keyed.camera.shutter, glm::vec2(-0.5f, 0.5f));
  ASSERT_EQ(keyed.volume.transformKeys.size(), 2u);
  const TransformKey open = transformAt(keyed.volume.transformKeys, -0.5f);
  EXPECT_EQ(open.translate, glm::vec3(1, 0, 0));
  EXPECT_EQ(open.rotateDeg, glm::vec3(0, 100, 0));
  EXPECT_EQ(keyed.volume.worldFromVdbWorld, transformMatrix(open));
  EXPECT_TRUE(transformMoves(keyed.volume.transformKeys, -0.5f, 0.5f));
  EXPECT_FALSE(transformMoves(keyed.volume.transformKeys, 0.5f, 0.5f)) << "a closed shutter";
  EXPECT_FALSE(transformMoves(keyed.volume.transformKeys, 2.0f, 3.0f)) << "past the last key: held";
  EXPECT_TRUE(transformMoves(keyed.volume.transformKeys, 0.9f, 3.0f));
  EXPECT_EQ(transformAt(keyed.volume.transformKeys, -5.0f).translate, glm::vec3(0.0f)) << "held before the first key";
}

TEST(Scene, BadTransformKeysAndShutterNameTheField) {
  auto err = [](const std::string& volumeTransform, const std::string& camera = "{}") {
    return errorOf(R"({"camera": )" + camera + R"(, "volume": {"file": "v.vdb", "transform": )" + volumeTransform + "}}");
  };
  EXPECT_NE(err(R"([{"translate": [0, 0, 0]}])").find("volume.transform[0].time is required"), std::string::npos);
  EXPECT_NE(err(R"([{"time": 1}, {"time": 1}])").find("volume.transform[1].time = 1, must be greater"), std::string::npos);
  EXPECT_NE(err(R"([{"time": 0}, {"time": 1, "scale": 2}])").find("volume.transform[1].scale differs"), std::string::npos);
  EXPECT_NE(err(R"([])").find("empty array"), std::string::npos);
  EXPECT_NE(err(R"([{"time": 0, "spin": 1}])").find("unknown key volume.transform[0].spin"), std::string::npos);
  std::string many = "[";
  for (int i = 0; i <= EMBER_MOTION_MAX_KEYS; ++i) many += (i ? ", " : "") + std::string(R"({"time": )") + std::to_string(i) + "}";
  EXPECT_NE(err(many + "]").find("at most"), std::string::npos);
  EXPECT_NE(err("{}", R"({"shutter": [0.5, 0]})").find("camera.shutter = [0.5,0], must be [open, close]"), std::string::npos);
  EXPECT_NE(err("{}", R"({"shutter": 0.5})").find("camera.shutter must be an array of 2 numbers"), std::string::npos);
}

TEST(Scene, VolumeMotionKeysAndTheirErrors) {
  Scene s = loadScene(writeScene("vm.json", R"({"volume": {"file": "v.vdb",
    "motion": {"velocity_grid": "vel", "velocity_scale": 0.5, "fps": 30, "unit": "frame", "max_speed": 12}}})"));
  EXPECT_EQ(s.volume.motion.grid, "vel");
  EXPECT_EQ(s.volume.motion.scale, 0.5f);
  EXPECT_EQ(s.volume.motion.fps, 30.0f);
  EXPECT_TRUE(s.volume.motion.perFrame);
  EXPECT_EQ(s.volume.motion.maxSpeed, 12.0f);
  Scene d = loadScene(writeScene("vd.json", R"({"volume": {"file": "v.vdb"}})"));
  EXPECT_EQ(d.volume.motion.grid, "");
  EXPECT_EQ(d.volume.motion.fps, 24.0f);
  EXPECT_FALSE(d.volume.motion.perFrame);
  auto err = [](const std::string& motion) {
    return errorOf(R"({"volume": {"file": "v.vdb", "motion": )" + motion + "}}");
  };
  EXPECT_NE(err(R"({"unit": "minute"})").find("volume.motion.unit = \"minute\", must be one of second, frame"), std::string::npos);
  EXPECT_NE(err(R"({"fps": 0})").find("volume.motion.fps = 0, must lie in"), std::string::npos);
  EXPECT_NE(err(R"({"max_speed": -1})").find("volume.motion.max_speed = -1, must lie in"), std::string::npos);
  EXPECT_NE(err(R"({"velocity_grid": ""})").find("volume.motion.velocity_grid is empty"), std::string::npos);
  EXPECT_NE(err(R"({"blur": 1})").find("unknown key volume.motion.blur"), std::string::npos);
}

// volume.convention "blender" with a Principled Volume: Cycles' sockets become ember's
// material (extinction = density x (color + max(1 - color, 0) max(1 - sqrt(absorption), 0))).
TEST(Scene, PrincipledVolumeBecomesEmbersMaterial) {
  Scene s = loadScene(writeScene("pv.json", R"({"volume": {"file": "v.vdb", "convention": "blender",
      "principled_volume": {"color": [0.8, 0.8, 0.8], "density": 2.5, "anisotropy": 0.3, "blackbody_intensity": 1,
                            "temperature": 1200, "blackbody_tint": [1, 0.5, 0.25]}}})"));
  EXPECT_EQ(s.volume.convention, VolumeConvention::Blender);
  EXPECT_EQ(s.volume.voxelPlacement, 0.5);
  EXPECT_EQ(s.volume.densityGrid, "density");
  EXPECT_FLOAT_EQ(s.volume.sigmaTScale, 2.5f);  // absorption colour black: extinction = density
  EXPECT_FLOAT_EQ(s.volume.albedo.x, 0.8f);
  EXPECT_FLOAT_EQ(s.volume.phaseG, 0.3f);
  EXPECT_EQ(s.volume.emission.mode, EmissionMode::Blackbody);
  EXPECT_EQ(s.volume.emission.law, BlackbodyLaw::Cycles);
  EXPECT_EQ(s.volume.emission.grid, "temperature");
  EXPECT_FLOAT_EQ(s.volume.emission.temperatureScale, 1200.0f);
  EXPECT_EQ(s.volume.emission.tint, glm::vec3(1, 0.5, 0.25));
  EXPECT_EQ(s.volume.emission.weighting, EmissionWeighting::None);
  // Grey absorption colour: color 0.5, absorption 0.25 -> sqrt 0.5: extinction 0.5 + 0.5 x 0.5 = 0.75.
  Scene g = loadScene(writeScene("pv2.json", R"({"volume": {"file": "v.vdb", "convention": "blender",
      "principled_volume": {"absorption_color": 0.25}}})"));
  EXPECT_FLOAT_EQ(g.volume.sigmaTScale, 0.75f);
  EXPECT_FLOAT_EQ(g.volume.albedo.x, 0.5f / 0.75f);
  EXPECT_EQ(g.volume.emission.mode, EmissionMode::None) << "Cycles' defaults emit nothing";
  // Emission Strength driven by an attribute.
  Scene e = loadScene(writeScene("pv3.json", R"({"volume": {"file": "v.vdb", "convention": "blender",
      "principled_volume": {"emission_strength": 4, "emission_strength_attribute": "flame", "emission_color": [1, 0.5, 0]}}})"));
  EXPECT_EQ(e.volume.emission.mode, EmissionMode::Grid);
  EXPECT_EQ(e.volume.emission.grid, "flame");
  EXPECT_FLOAT_EQ(e.volume.emission.scale, 4.0f);
  // The older spelling: volume.emission.convention "blender" is volume.convention "blender" on ember's keys.
  Scene old = loadScene(writeScene("old.json", R"({"volume": {"file": "v.vdb", "emission": {"temperature_grid": "t",
      "convention": "blender"}}})"));
  EXPECT_EQ(old.volume.convention, VolumeConvention::Blender);
  EXPECT_EQ(old.volume.voxelPlacement, 0.5);
  EXPECT_EQ(old.volume.emission.law, BlackbodyLaw::Cycles);
  EXPECT_FLOAT_EQ(old.volume.emission.temperatureScale, 1000.0f);
  Scene d = loadScene(writeScene("default.json", R"({"volume": {"file": "v.vdb"}})"));
  EXPECT_EQ(d.volume.convention, VolumeConvention::OpenVdb);
  EXPECT_EQ(d.volume.voxelPlacement, 0.0);
}

TEST(Scene, ConventionErrorsNameTheField) {
  struct Case { const char* json; const char* field; };
  const Case cases[] = {
      {R"({"volume": {"file": "v.vdb", "convention": "houdini"}})", "volume.convention"},
      {R"({"volume": {"file": "v.vdb", "convention": "blender", "emission": {"convention": "pbrt"}}})", "volume.emission.convention"},
      {R"({"volume": {"file": "v.vdb", "principled_volume": {}}})", "volume.principled_volume"},
      {R"({"volume": {"file": "v.vdb", "convention": "blender", "albedo": 0.5, "principled_volume": {}}})", "volume.albedo"},
      {R"({"volume": {"file": "v.vdb", "convention": "blender", "principled_volume": {"colour": 1}}})",
       "volume.principled_volume.colour"},
      {R"({"volume": {"file": "v.vdb", "convention": "blender", "principled_volume": {"color": [1, 0.5, 0.5],
          "absorption_color": [0.5, 0.5, 0.5]}}})", "volume.principled_volume.color"},
      {R"({"volume": {"file": "v.vdb", "convention": "blender", "principled_volume": {"color_attribute": "color"}}})",
       "volume.principled_volume.color_attribute"},
      {R"({"volume": {"file": "v.vdb", "convention": "blender", "principled_volume": {"emission_strength": 1}}})",
       "volume.principled_volume.emission_strength"},
      {R"({"volume": {"file": "v.vdb", "convention": "blender", "principled_volume": {"emission_strength": 1,
          "emission_strength_attribute": "flame", "blackbody_intensity": 1}}})", "volume.principled_volume"},
      {R"({"volume": {"file": "v.vdb", "convention": "blender", "emission": {"temperature_grid": "t",
          "reference_kelvin": 1500}}})", "volume.emission.reference_kelvin"},
  };
  for (const Case& c : cases) {
    try {
      loadScene(writeScene("bad-convention.json", c.json));
      ADD_FAILURE() << "accepted: " << c.json;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.field), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad-convention.json"), std::string::npos) << e.what();
    }
  }
}

// volume.convention "pbrt" with pbrt-v4's nanovdb parameters, read as pbrt reads them.
TEST(Scene, PbrtMediumReadsAsPbrtReadsIt) {
  Scene s = loadScene(writeScene("pbrt.json", R"({"volume": {"file": "v.vdb", "convention": "pbrt",
      "pbrt_medium": {"sigma_a": [0.5, 0.5, 0.5], "sigma_s": 1.5, "scale": 3, "g": 0.2, "Lescale": 2,
                      "temperaturecutoff": 300, "temperaturescale": 1.5}}})"));
  EXPECT_EQ(s.volume.voxelPlacement, 0.0);
  EXPECT_FLOAT_EQ(s.volume.sigmaTScale, 6.0f);  // 3 x (0.5 + 1.5)
  EXPECT_FLOAT_EQ(s.volume.albedo.x, 0.75f);
  EXPECT_FLOAT_EQ(s.volume.phaseG, 0.2f);
  const EmissionSpec& e = s.volume.emission;
  EXPECT_EQ(e.mode, EmissionMode::Blackbody);
  EXPECT_EQ(e.law, BlackbodyLaw::Pbrt);
  EXPECT_EQ(e.grid, "temperature");
  EXPECT_FLOAT_EQ(e.scale, 2.0f);
  EXPECT_FLOAT_EQ(e.temperatureOffset, 300.0f) << "temperaturecutoff is temperatureoffset's default";
  EXPECT_FLOAT_EQ(e.temperatureScale, 1.5f);
  EXPECT_EQ(e.temperatureMapping, TemperatureMapping::OffsetThenScale);
  EXPECT_FLOAT_EQ(e.temperatureCutoff, 100.0f) << "pbrt's hard-coded 100 K";
  EXPECT_EQ(e.weighting, EmissionWeighting::Absorption);
  Scene o = loadScene(writeScene("pbrt2.json", R"({"volume": {"file": "v.vdb", "convention": "pbrt",
      "pbrt_medium": {"temperaturecutoff": 300, "temperatureoffset": 50}}})"));
  EXPECT_FLOAT_EQ(o.volume.emission.temperatureOffset, 50.0f);
  for (const char* bad : {R"({"volume": {"file": "v.vdb", "pbrt_medium": {}}})",
                          R"({"volume": {"file": "v.vdb", "convention": "pbrt", "pbrt_medium": {"sigma_a": [1, 0, 0]}}})",
                          R"({"volume": {"file": "v.vdb", "convention": "pbrt", "sigma_t_scale": 2, "pbrt_medium": {}}})"}) {
    try {
      loadScene(writeScene("bad-pbrt.json", bad));
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("volume."), std::string::npos) << e.what();
    }
  }
}

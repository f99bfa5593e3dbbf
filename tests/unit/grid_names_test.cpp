// Grids picked by the names tools write when a scene names none (volume/vdb/grid_names.h).
#include <gtest/gtest.h>

#include "volume/vdb/grid_names.h"

using namespace ember;

namespace {

VolumeSpec unnamed(bool emission) {
  VolumeSpec s;  // density_grid left out
  if (emission) s.emission.mode = EmissionMode::Auto;  // "emission": {} naming no grid
  return s;
}

std::string thrown(VolumeSpec s, const std::vector<GridNameType>& grids) {
  try {
    chooseGrids(s, grids, "f.vdb");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(GridNames, RolesByTheNamesToolsWrite) {
  EXPECT_EQ(gridRoleOf("density"), GridRole::Density);
  EXPECT_EQ(gridRoleOf("density[1]"), GridRole::Density);
  EXPECT_EQ(gridRoleOf("temperature"), GridRole::Temperature);
  EXPECT_EQ(gridRoleOf("heat"), GridRole::Temperature);
  EXPECT_EQ(gridRoleOf("flame"), GridRole::Flame);
  EXPECT_EQ(gridRoleOf("flames"), GridRole::Flame);
  for (const char* v : {"vel", "velocity", "v", "vel.x", "vel_y", "velocity.z", "v_x"}) EXPECT_EQ(gridRoleOf(v), GridRole::Velocity) << v;
  for (const char* o : {"cloud", "densityx", "vel.w", "fuel", "d[x]"}) EXPECT_EQ(gridRoleOf(o), GridRole::Other) << o;
}

TEST(GridNames, HoudiniPyroPicksDensityAndTemperature) {
  VolumeSpec s = unnamed(true);
  auto notes = chooseGrids(s, {{"density", "float"}, {"temperature", "float"}, {"flame", "float"}, {"vel", "vec3s"}}, "f.vdb");
  EXPECT_EQ(s.densityGrid, "density");
  EXPECT_EQ(s.emission.mode, EmissionMode::Blackbody);
  EXPECT_EQ(s.emission.grid, "temperature");
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_NE(notes[1].find("temperature"), std::string::npos) << notes[1];
}

TEST(GridNames, FlameEmitsWhereNoTemperatureIs) {
  VolumeSpec s = unnamed(true);
  chooseGrids(s, {{"density", "float"}, {"flames", "float"}}, "f.vdb");
  EXPECT_EQ(s.emission.mode, EmissionMode::Grid);
  EXPECT_EQ(s.emission.grid, "flames");
  VolumeSpec b = unnamed(true);
  chooseGrids(b, {{"density", "double"}, {"heat", "float"}, {"flame", "float"}}, "f.vdb");
  EXPECT_EQ(b.emission.mode, EmissionMode::Blackbody) << "Blender's heat is a temperature";
  EXPECT_EQ(b.emission.grid, "heat");
}

TEST(GridNames, WhatTheSceneNamesIsKept) {
  VolumeSpec s;
  s.densityGrid = "smoke";
  s.emission.mode = EmissionMode::Grid;
  s.emission.grid = "fire";
  EXPECT_TRUE(chooseGrids(s, {{"density", "float"}, {"temperature", "float"}}, "f.vdb").empty());
  EXPECT_EQ(s.densityGrid, "smoke");
  EXPECT_EQ(s.emission.grid, "fire");
  VolumeSpec none = unnamed(false);
  chooseGrids(none, {{"density", "float"}, {"temperature", "float"}}, "f.vdb");
  EXPECT_EQ(none.emission.mode, EmissionMode::None) << "no volume.emission: nothing emits, whatever the file holds";
}

TEST(GridNames, DuplicatesTakeTheBaseNameAndALoneGridIsTheDensity) {
  VolumeSpec d = unnamed(false);
  chooseGrids(d, {{"density[0]", "float"}, {"density[1]", "float"}}, "f.vdb");
  EXPECT_EQ(d.densityGrid, "density") << "the loader then takes density[0] and warns";
  VolumeSpec lone = unnamed(false);
  auto notes = chooseGrids(lone, {{"cloud", "float"}, {"vel", "vec3s"}, {"temperature", "float"}}, "f.vdb");
  EXPECT_EQ(lone.densityGrid, "cloud");
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("only other scalar grid"), std::string::npos) << notes[0];
}

TEST(GridNames, NoFittingGridIsAOneLineErrorNamingTheKey) {
  const std::string two = thrown(unnamed(false), {{"cloud", "float"}, {"smoke", "float"}});
  for (const char* m : {"f.vdb", "volume.density_grid", "\"cloud\" (float)", "\"smoke\" (float)"})
    EXPECT_NE(two.find(m), std::string::npos) << m << " in " << two;
  EXPECT_NE(thrown(unnamed(false), {{"vel", "vec3s"}}).find("volume.density_grid"), std::string::npos)
      << "a vector grid is not a density";
  const std::string noEmission = thrown(unnamed(true), {{"density", "float"}, {"fuel", "float"}});
  for (const char* m : {"volume.emission", "\"temperature\"", "\"flame\"", "\"fuel\""})
    EXPECT_NE(noEmission.find(m), std::string::npos) << m << " in " << noEmission;
  EXPECT_EQ(two.find('\n'), std::string::npos);
}

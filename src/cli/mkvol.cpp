// ember mkvol KIND OUT.vdb: procedural volumes for scenes and tests.
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "scene/scene.h"
#include "volume/vdb/procedural.h"

namespace ember::cli {

void addMkvolCommand(CLI::App& app) {
  struct Args {
    std::string kind, out;
    ExplosionParams explosion;
    BoxParams box;
    std::string as = "openvdb";
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("mkvol", "Write a procedural volume as OpenVDB");
  c->add_option("kind", a->kind, "explosion | box")->required();
  c->add_option("out", a->out, "Output .vdb")->required();
  c->add_option("--res", a->explosion.resolution, "explosion: voxels across (default 128)");
  c->add_option("--seed", a->explosion.seed, "explosion: noise seed");
  c->add_flag("!--no-velocity", a->explosion.velocity, "explosion: without the \"vel\" grid (velocity blur)");
  c->add_option("--as", a->as, "explosion: openvdb (default: temperature in Kelvin, \"vel\") | blender (as Blender's "
                "fluid cache: temperature / 1000, \"velocity\"; render with volume.convention \"blender\")");
  c->add_option("--size", a->box.size, "box: voxels per side (default 16)");
  c->add_option("--voxel-size", a->box.voxelSize, "box: world size of a voxel (default 1/16)");
  c->add_option("--density", a->box.density, "box: density value");
  c->add_option("--emission", a->box.emission, "box: emission value");
  c->callback([a] {
    if (a->kind == "explosion") {
      if (a->explosion.resolution < 8 || a->explosion.resolution > 2048)
        throw InputError(fmt::format("--res {}: must lie in [8, 2048]", a->explosion.resolution));
      if (a->as != "openvdb" && a->as != "blender")
        throw InputError(fmt::format("--as {}: must be one of openvdb, blender", a->as));
      a->explosion.blender = a->as == "blender";
      writeExplosionVdb(a->out, a->explosion);
    } else if (a->kind == "box") {
      if (a->box.size < 1 || a->box.size > 1024) throw InputError(fmt::format("--size {}: must lie in [1, 1024]", a->box.size));
      if (!(a->box.voxelSize > 0)) throw InputError("--voxel-size must be > 0");
      writeBoxVdb(a->out, a->box);
    } else {
      throw InputError(fmt::format("mkvol: unknown kind \"{}\" (explosion, box)", a->kind));
    }
    std::cout << "wrote " << a->out << "\n";
  });
}

}  // namespace ember::cli

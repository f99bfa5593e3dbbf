// Writes VDB files with defects for the bad-input tests: nan.vdb (one NaN
// density voxel), negative.vdb (small negative densities), vec.vdb (a vector
// grid named "density").
#include <openvdb/openvdb.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <string>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: ember_make_test_vdbs OUTDIR\n";
    return 2;
  }
  std::string dir = argv[1];
  openvdb::initialize();
  auto box = [](float value) {
    auto g = openvdb::FloatGrid::create(0.0f);
    g->setName("density");
    g->setTransform(openvdb::math::Transform::createLinearTransform(1.0 / 16));
    g->tree().denseFill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(15)), value, true);
    auto e = openvdb::FloatGrid::create(0.0f);
    e->setName("emission");
    e->setTransform(g->transform().copy());
    e->tree().denseFill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(15)), 1.0f, true);
    return std::make_pair(g, e);
  };
  {
    auto [g, e] = box(1.0f);
    g->tree().setValue(openvdb::Coord(3, 4, 5), std::numeric_limits<float>::quiet_NaN());
    openvdb::io::File(dir + "/nan.vdb").write({g, e});
  }
  {
    auto [g, e] = box(1.0f);
    g->tree().setValue(openvdb::Coord(1, 1, 1), -0.01f);
    g->tree().setValue(openvdb::Coord(2, 1, 1), -0.25f);
    openvdb::io::File(dir + "/negative.vdb").write({g, e});
  }
  {
    auto v = openvdb::Vec3SGrid::create();
    v->setName("density");
    v->tree().setValue(openvdb::Coord(0), openvdb::Vec3s(1, 2, 3));
    openvdb::io::File(dir + "/vec.vdb").write({v});
  }
  return 0;
}

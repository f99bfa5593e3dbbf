#include "volume/vdb/grid_resampling.h"

#include <openvdb/tools/Interpolation.h>
#include <openvdb/tree/LeafManager.h>

#include <array>
#include <cmath>

#include "shared/bindings.h"

namespace ember {
namespace {

// The target index box covering source index box `b` grown by `grow` source voxels.
openvdb::CoordBBox targetBox(const openvdb::CoordBBox& b, double grow, const openvdb::math::Transform& source,
                             const openvdb::math::Transform& target) {
  openvdb::Vec3d lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (int k = 0; k < 8; ++k) {
    const openvdb::Vec3d c((k & 1 ? b.max().x() + grow : b.min().x() - grow), (k & 2 ? b.max().y() + grow : b.min().y() - grow),
                           (k & 4 ? b.max().z() + grow : b.min().z() - grow));
    const openvdb::Vec3d t = target.worldToIndex(source.indexToWorld(c));
    lo = openvdb::math::minComponent(lo, t);
    hi = openvdb::math::maxComponent(hi, t);
  }
  // Target voxels whose centres lie in [lo, hi] (plus a voxel against rounding).
  return openvdb::CoordBBox(openvdb::Coord(int(std::floor(lo.x())) - 1, int(std::floor(lo.y())) - 1, int(std::floor(lo.z())) - 1),
                            openvdb::Coord(int(std::ceil(hi.x())) + 1, int(std::ceil(hi.y())) + 1, int(std::ceil(hi.z())) + 1));
}

}  // namespace

openvdb::FloatGrid::Ptr resampleOntoIndexSpace(const openvdb::FloatGrid& source, const openvdb::math::Transform& target,
                                               uint32_t filter) {
  auto out = openvdb::FloatGrid::create(source.background());
  out->setTransform(target.copy());
  out->setGridClass(source.getGridClass());
  out->setName(source.getName());
  // Trilinear reads the 8 voxels around a point: a source voxel reaches one voxel
  // beyond itself. Nearest reaches half a voxel.
  const double grow = filter == EMBER_FILTER_NEAREST ? 0.5 : 1.0;
  const openvdb::math::Transform& from = source.transform();
  // Topology: every region the source's field can reach, as target voxels.
  openvdb::MaskTree mask;
  for (auto leaf = source.tree().cbeginLeaf(); leaf; ++leaf)
    mask.fill(targetBox(leaf->getNodeBoundingBox(), grow, from, target), true, true);
  openvdb::FloatTree::ValueOnCIter tiles = source.tree().cbeginValueOn();
  tiles.setMaxDepth(openvdb::FloatTree::ValueOnCIter::LEAF_DEPTH - 1);
  for (; tiles; ++tiles) mask.fill(targetBox(tiles.getBoundingBox(), grow, from, target), true, true);
  out->tree().topologyUnion(mask);
  out->tree().voxelizeActiveTiles();
  // Values, in parallel over the target's leaves: the source's own filtered value
  // at each target voxel's world position.
  openvdb::tree::LeafManager<openvdb::FloatTree> leaves(out->tree());
  leaves.foreach([&](openvdb::FloatTree::LeafNodeType& leaf, size_t) {
    auto acc = source.getConstAccessor();
    for (auto v = leaf.beginValueOn(); v; ++v) {
      const openvdb::Vec3d p = from.worldToIndex(target.indexToWorld(v.getCoord()));
      v.setValue(filter == EMBER_FILTER_NEAREST ? openvdb::tools::PointSampler::sample(acc, p)
                                                : openvdb::tools::BoxSampler::sample(acc, p));
    }
  });
  // Voxels the field does not reach read the background anyway: keep the grid sparse.
  out->tree().prune();
  return out;
}

}  // namespace ember

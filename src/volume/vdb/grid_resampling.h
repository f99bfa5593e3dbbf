// A grid written in another index space than the density's (another voxel size,
// an offset of part of a voxel, a rotation: Houdini's and Blender's temperature,
// heat and flame grids) sampled onto the density grid's voxels, so that the
// bricks' one lattice holds it. Each target voxel takes the source grid's own
// filtered value at that voxel's world position: trilinear in the source's index
// space (or its nearest voxel, for nearest filtering), with the source's
// placement, so the field ember interpolates passes through the source's field
// at every lattice point. (OpenVDB's resampleToMatch does not: it carries a
// constant region's value over its whole edge, 1.0 where the trilinear field
// is 0.25; docs/design.md "Grids in other index spaces" measures both.)
#pragma once
#include <openvdb/openvdb.h>

#include <cstdint>

namespace ember {

// `source` sampled at the voxels of `target`'s index space that its field can
// reach (its active voxels and tiles, grown by the filter's support); the
// result has `target`'s transform and `source`'s background and class.
openvdb::FloatGrid::Ptr resampleOntoIndexSpace(const openvdb::FloatGrid& source, const openvdb::math::Transform& target,
                                               uint32_t filter);

}  // namespace ember

// Motion over the shutter (issue 16): the camera's shutter interval and the
// volume's transform keys, in frames on one time axis (0: the frame rendered).
// A path draws one time in [open, close] and every lookup of that path sees the
// volume where it is at that time (docs/design.md, "Motion blur").
#pragma once
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace ember {

// One key of volume.transform: the transform after the VDB's own, as the static
// form writes it (translate, then rotate z, y, x, then scale). Keys rotate by
// interpolating the three angles linearly, as animation tools' Euler channels do,
// so one pair of keys may spin a volume past half a turn.
struct TransformKey {
  float time = 0.0f;            // frames
  glm::vec3 translate{0.0f};
  glm::vec3 rotateDeg{0.0f};    // x, then y, then z
  glm::vec3 scale{1.0f};        // the same in every key: keys move and rotate, they do not deform
};

// translate * Rz * Ry * Rx * scale.
glm::mat4 transformMatrix(const TransformKey& k);
// The transform at `time`: piecewise linear between keys (angles too), held
// before the first and after the last. `keys` sorted by time, not empty.
TransformKey transformAt(const std::vector<TransformKey>& keys, float time);
// Whether the keys place the volume differently anywhere in [open, close].
bool transformMoves(const std::vector<TransformKey>& keys, float open, float close);

}  // namespace ember

#include "scene/motion.h"

#include <glm/gtc/matrix_transform.hpp>

namespace ember {

glm::mat4 transformMatrix(const TransformKey& k) {
  glm::mat4 m = glm::translate(glm::mat4(1), k.translate);
  m = glm::rotate(m, glm::radians(k.rotateDeg.z), glm::vec3(0, 0, 1));
  m = glm::rotate(m, glm::radians(k.rotateDeg.y), glm::vec3(0, 1, 0));
  m = glm::rotate(m, glm::radians(k.rotateDeg.x), glm::vec3(1, 0, 0));
  return glm::scale(m, k.scale);
}

TransformKey transformAt(const std::vector<TransformKey>& keys, float time) {
  if (time <= keys.front().time) return keys.front();
  if (time >= keys.back().time) return keys.back();
  size_t i = 0;
  while (keys[i + 1].time < time) ++i;
  const TransformKey &a = keys[i], &b = keys[i + 1];
  const float s = (time - a.time) / (b.time - a.time);
  TransformKey k = a;
  k.time = time;
  k.translate = glm::mix(a.translate, b.translate, s);
  k.rotateDeg = glm::mix(a.rotateDeg, b.rotateDeg, s);
  return k;
}

bool transformMoves(const std::vector<TransformKey>& keys, float open, float close) {
  if (keys.size() < 2 || !(open < close)) return false;
  const TransformKey first = transformAt(keys, open);
  // Keys inside the shutter and its end: piecewise linear, so equal there means equal throughout.
  std::vector<float> times{close};
  for (const TransformKey& k : keys)
    if (k.time > open && k.time < close) times.push_back(k.time);
  for (float t : times) {
    const TransformKey k = transformAt(keys, t);
    if (k.translate != first.translate || k.rotateDeg != first.rotateDeg) return true;
  }
  return false;
}

}  // namespace ember

// Transform blur (scene/motion.h, docs/design.md "Motion blur"): a path's time
// places the volume by its keys, and the path's world maps into the brick
// grid's local index space through that placement. Without EMBER_EFFECT_MOTION
// these are the grid's own transforms (the same instructions as a static build).
#ifndef EMBER_MOTION_GLSL
#define EMBER_MOTION_GLSL
#include "lib/resources.glsl"

// Transform keys move the volume; paths draw a time when they do or a velocity grid advects it.
bool has_motion() { return has_effect(EMBER_EFFECT_MOTION); }
bool has_path_time() { return has_effect(EMBER_EFFECT_MOTION | EMBER_EFFECT_VELOCITY); }

// World <-> local index space for one path time.
struct GridFrame {
  mat4 index_from_world;
  mat4 world_from_index;
};

// Rotation about x, then y, then z (radians), as glm::rotate composes the keys on the host.
mat3 motion_rotation(vec3 a) {
  vec3 c = cos(a), s = sin(a);
  mat3 rx = mat3(1.0, 0.0, 0.0, 0.0, c.x, s.x, 0.0, -s.x, c.x);
  mat3 ry = mat3(c.y, 0.0, -s.y, 0.0, 1.0, 0.0, s.y, 0.0, c.y);
  mat3 rz = mat3(c.z, s.z, 0.0, -s.z, c.z, 0.0, 0.0, 0.0, 1.0);
  return rz * ry * rx;
}

GridFrame grid_frame(float time) {
  GridFrame g;
  if (!has_motion()) {
    g.index_from_world = frame.grid.index_from_world;
    g.world_from_index = frame.grid.world_from_index;
    return g;
  }
  // The keys' translate and angles, piecewise linear in time, held outside the keys.
  uint n = frame.motion.key_count;
  uint i = 0u;
  while (i + 2u < n && frame.motion.keys[i + 1u].time < time) ++i;
  MotionKey a = frame.motion.keys[i], b = frame.motion.keys[i + 1u];
  float s = clamp((time - a.time) / (b.time - a.time), 0.0, 1.0);
  mat3 r = motion_rotation(mix(a.rotate, b.rotate, s));
  vec3 t = mix(a.translate, b.translate, s);
  // world = r * object + t; its inverse is rigid: object = r^T (world - t).
  mat4 world_from_object = mat4(vec4(r[0], 0.0), vec4(r[1], 0.0), vec4(r[2], 0.0), vec4(t, 1.0));
  mat3 rt = transpose(r);
  mat4 object_from_world = mat4(vec4(rt[0], 0.0), vec4(rt[1], 0.0), vec4(rt[2], 0.0), vec4(-(rt * t), 1.0));
  g.index_from_world = frame.motion.index_from_object * object_from_world;
  g.world_from_index = world_from_object * frame.motion.object_from_index;
  return g;
}

#endif

// Bare kernels for `ember bench` (src/cli/bench.cpp): the work a renderer step
// is made of, on the scene's own brick grid, without the estimators around it.
// Lane i walks its own random rays through the grid's box (local index space,
// t in world units as the renderer's, for cubic voxels) until it has done
// pc.sample_index operations:
//   BENCH_DDA          bricks crossed by the brick DDA (rays restart at the far side)
//   BENCH_LOOKUP       trilinear lookups of all 4 channels through the bricks, ~1 voxel apart
//   BENCH_SIGMA        the same, sigma_t only
//   BENCH_DENSE_LOOKUP / BENCH_DENSE_SIGMA: the same field as one dense float4 array
//   BENCH_TRACKING     delta tracking steps (tentative collisions and bricks), no emission
// paths[i].steps receives the operations done, paths[i].radiance.x a checksum
// (so no load is optimised away).
#ifndef EMBER_BENCH_GLSL
#define EMBER_BENCH_GLSL
#include "lib/tracking.glsl"

// The same field as a dense array over the table's voxels (x fastest), bound
// where the path list lives (the bench does not use it).
layout(set = 0, binding = EMBER_BINDING_PATH_LIST, scalar) readonly buffer Dense { vec4 dense[]; };

ivec3 dense_dims() { return ivec3(frame.grid.brick_dims) * EMBER_BRICK_SIZE; }

vec4 dense_voxel(ivec3 v) {
  ivec3 n = dense_dims();
  return dense[v.x + n.x * (v.y + n.y * v.z)];
}

vec4 dense_trilinear(vec3 p) {
  ivec3 n = dense_dims();
  vec3 c = clamp(floor(p), vec3(0.0), vec3(n - 2));
  vec3 f = clamp(p - c, 0.0, 1.0);
  ivec3 i = ivec3(c);
  vec4 s = vec4(0.0);
  for (uint k = 0u; k < 8u; ++k) s += trilinear_weight(f, k) * dense_voxel(i + ivec3(k & 1u, (k >> 1u) & 1u, (k >> 2u) & 1u));
  return s;
}

float dense_sigma_t(vec3 p) {
  ivec3 n = dense_dims();
  vec3 c = clamp(floor(p), vec3(0.0), vec3(n - 2));
  vec3 f = clamp(p - c, 0.0, 1.0);
  ivec3 i = ivec3(c);
  float s = 0.0;
  for (uint k = 0u; k < 8u; ++k) s += trilinear_weight(f, k) * dense_voxel(i + ivec3(k & 1u, (k >> 1u) & 1u, (k >> 2u) & 1u)).x;
  return s;
}

// A random ray of lane i through the grid's box: from a sphere around it toward a point inside.
void bench_ray(uint lane, uint round, out vec3 o, out vec3 d, out vec2 span) {
  Rng rng = rng_make(lane, round, frame.seed, 0u);
  vec3 lo = frame.grid.bounds_min, hi = frame.grid.bounds_max;
  vec3 centre = 0.5 * (lo + hi);
  float radius = length(hi - lo);
  vec3 target = lo + (hi - lo) * vec3(rng_next(rng), rng_next(rng), rng_next(rng));
  float z = 1.0 - 2.0 * rng_next(rng), phi = 6.2831853 * rng_next(rng);
  float r = sqrt(max(0.0, 1.0 - z * z));
  o = centre + radius * vec3(r * cos(phi), r * sin(phi), z);
  d = normalize(target - o) / frame.grid.voxel_world_length;
  span = grid_clip(o, d);
}

void bench_main(uint lane) {
  const uint ops = pc.sample_index;
  float checksum = 0.0;
  uint done = 0u, round = 0u;
  while (done < ops) {
    vec3 o, d;
    vec2 span;
    bench_ray(lane, round++, o, d, span);
    if (span.x >= span.y) continue;
#if defined(BENCH_DDA)
    Dda s = brick_dda_begin(o, d, span.x);
    while (brick_inside(s.cell) && s.t < span.y && done < ops) {
      checksum += brick_at(s.cell).sigma_t_majorant;
      dda_advance(s);
      ++done;
    }
#elif defined(BENCH_TRACKING)
    Rng rng = rng_make(lane, round, frame.seed, 7u);
    uint steps = 0u;
    bool collided;
    vec3 collision_origin;
    vec2 first = vec2(rng_next(rng), rng_next(rng));
    checksum += track_delta(o + span.x * d, d, span.y - span.x, first, rng, steps, collided, collision_origin);
    done += max(steps, 1u);
#else
    Rng rng = rng_make(lane, round, frame.seed, 9u);
    const float h = frame.grid.voxel_world_length;
    for (float t = span.x + h * rng_next(rng); t < span.y && done < ops; t += h * (0.5 + rng_next(rng))) {
      vec3 p = o + t * d;
#if defined(BENCH_LOOKUP)
      vec4 v = grid_all(p);
      checksum += v.x + v.y + v.z + v.w;
#elif defined(BENCH_SIGMA)
      checksum += grid_sigma_t(p);
#elif defined(BENCH_DENSE_LOOKUP)
      vec4 v = dense_trilinear(p);
      checksum += v.x + v.y + v.z + v.w;
#elif defined(BENCH_DENSE_SIGMA)
      checksum += dense_sigma_t(p);
#endif
      ++done;
    }
#endif
  }
  paths[lane].steps = done;
  paths[lane].radiance.x = checksum;
}

#endif

#version 460
#extension GL_GOOGLE_include_directive : require
// scatter: at each active path's collision, weights the throughput by the
// albedo, applies Russian roulette from depth rr_depth on (unbiased: survivors
// are divided by their survival probability), and samples the next direction
// from the Henyey-Greenstein phase function. Reads and writes: paths. One
// invocation per path. Runs only when the scene scatters (albedo > 0).
#include "lib/resources.glsl"

layout(local_size_x = EMBER_WORKGROUP_SIZE) in;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.pixel_count) return;
  PathState p = paths[i];
  if (p.alive == 0u) return;
  Rng rng = rng_make(p.pixel, p.sample_index, frame.seed, p.rng_dimension);
  p.throughput *= frame.albedo;  // collision estimator of in-scattering: sigma_s / sigma_t
  p.depth += 1u;
  if (p.depth >= frame.rr_depth) {
    float survive = min(max_component(p.throughput), 0.95);
    if (rng_next(rng) >= survive) {
      p.alive = 0u;
    } else {
      p.throughput /= survive;
    }
  }
  if (p.alive != 0u) {
    float cos_theta = hg_sample_cos(frame.phase_g, rng_next(rng));
    p.direction = direction_around(p.direction, cos_theta, rng_next(rng));
  }
  p.rng_dimension = rng.key.w;
  paths[i] = p;
}

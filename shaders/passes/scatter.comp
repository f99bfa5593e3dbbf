#version 460
#extension GL_GOOGLE_include_directive : require
// scatter: at each active path's collision, weights the throughput by the
// albedo, applies Russian roulette from depth rr_depth on (unbiased: survivors
// are divided by their survival probability), and samples the next direction
// from the Henyey-Greenstein phase function. With nee / nee-rr, the next
// segment's emission gets the MIS weight rho / (rho + p_e(w)) of the sampled
// direction. Reads and writes: paths. One invocation per path. Runs only when
// the scene scatters (albedo > 0).
#include "lib/next_event.glsl"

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
    p.emission_weight = 1.0;
    if (SPEC_TECHNIQUE != EMBER_TECHNIQUE_PT && frame.emission_brick_count > 0u) {
      float rho = hg_eval(cos_theta, frame.phase_g);
      vec3 o = (frame.grid.index_from_world * vec4(p.origin, 1.0)).xyz;
      vec3 d = (frame.grid.index_from_world * vec4(p.direction, 0.0)).xyz;
      p.emission_weight = rho / (rho + emission_pdf_solid_angle(o, d));
    }
  }
  p.rng_dimension = rng.key.w;
  paths[i] = p;
}

#version 460
#extension GL_GOOGLE_include_directive : require
// render_paths: the fused megakernel variant of one wave. One invocation runs
// a whole path of its pixel through the same stages as the wavefront passes
// (generate_camera_rays, then per bounce track_segments, integrate_next_events,
// scatter, then accumulate_film), keeping the path state in registers.
// Reads: frame, brick grid, emission alias table. Writes: film, counters.
// Produces the same samples as the wavefront (same random numbers, same order).
#include "lib/stage_generate_camera_rays.glsl"
#include "lib/stage_track_segments.glsl"
#include "lib/stage_integrate_next_events.glsl"
#include "lib/stage_scatter.glsl"
#include "lib/stage_accumulate_film.glsl"

layout(local_size_x = EMBER_WORKGROUP_SIZE) in;

void main() {
  uint j = gl_GlobalInvocationID.x;
  if (j >= pc.range_pixels) return;  // one sample per film pixel per wave
  uint q = wave_film_pixel(j);
  PathState p = generate_camera_ray(image_pixel(q), pc.sample_index);
  // Bounded: track_segments ends the path once depth reaches max_depth.
  while (true) {
    track_segments_path(p);
    if (p.alive == 0u) break;
    if (SPEC_TECHNIQUE != EMBER_TECHNIQUE_PT && SPEC_TECHNIQUE != EMBER_TECHNIQUE_FNEE_CONNECTED)
      integrate_next_events_path(p);
    scatter_path(p);
    if (p.alive == 0u) break;
  }
  FilmPixel f = film[q - pc.film_base];
  float largest = 0.0;
  accumulate_film_path(f, largest, p);
  film[q - pc.film_base] = f;
  atomicMax(counters[EMBER_COUNTER_MAX_SAMPLE], floatBitsToUint(largest));
}

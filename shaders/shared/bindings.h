// Descriptor binding numbers, workgroup sizes and enum values shared by host and
// shaders. The host computes group counts from the same macros.
#ifndef EMBER_BINDINGS_H
#define EMBER_BINDINGS_H

#define EMBER_WORKGROUP_SIZE 64

// One descriptor set (set 0) shared by every pass.
#define EMBER_BINDING_FRAME 0         // FrameConstants (storage, read-only)
#define EMBER_BINDING_BRICK_HEADERS 1 // uint64 device address of BrickHeader[brick_count]
#define EMBER_BINDING_BRICK_VOXELS 2  // uint64[]: device address of each voxel page (blocks of quantised voxel channels)
#define EMBER_BINDING_RAYS 3          // PathState[path slots of a wave]
#define EMBER_BINDING_FILM 4          // FilmPixel[]: one chunk of the film (pixels film_base.. of the wave's push constants)
#define EMBER_BINDING_COUNTERS 5      // uint[EMBER_COUNTER_COUNT]: what a render reports besides its image
#define EMBER_BINDING_EMISSION 6      // uint64 address per page of AliasSlot[emission_brick_count]: alias table of the brick power distribution
#define EMBER_BINDING_ENVIRONMENT_TEXELS 7 // EnvironmentTexel[width*height], rows top (y up) to bottom
#define EMBER_BINDING_ENVIRONMENT_ALIAS 8  // AliasSlot[alias_count]: alias table over texels (weight x solid angle)
#define EMBER_BINDING_PATH_LIST 9          // PathListHeader, then uint[]: indices of the paths still alive
#define EMBER_BINDING_COUNT 10

// Counters (EMBER_BINDING_COUNTERS), cleared with the film.
#define EMBER_COUNTER_NON_FINITE 0     // samples skipped because they were NaN or infinite
#define EMBER_COUNTER_CUT_SEGMENTS 1   // tracking walks (segments, shadow rays) stopped by max_steps: biased
#define EMBER_COUNTER_MAX_SAMPLE 2     // float bits of the largest |sample| in any channel (heavy tails show here)
#define EMBER_COUNTER_ABOVE_MAJORANT 3 // velocity-blurred lookups whose sigma_t exceeded their cell's majorant: biased
#define EMBER_COUNTER_COUNT 4

// Specialisation constants, the one definition both sides derive from:
// X(constant id, GLSL name, host member of vkx::SpecConstants, default). Ids are
// 0..EMBER_SPEC_COUNT-1 in this order (the host packs the values by id).
#define EMBER_SPEC_CONSTANTS(X)                                   \
  X(0, SPEC_FILTER, filter, EMBER_FILTER_TRILINEAR)               \
  X(1, SPEC_STORAGE, storage, EMBER_STORAGE_FLOAT)                \
  X(2, SPEC_ESTIMATOR, estimator, EMBER_ESTIMATOR_LINE)           \
  X(3, SPEC_COMBINED_WEIGHT, combinedWeight, EMBER_WEIGHT_MAJORANT) \
  X(4, SPEC_TECHNIQUE, technique, EMBER_TECHNIQUE_PT)             \
  X(5, SPEC_EFFECTS, effects, EMBER_EFFECTS_ALL) /* EMBER_EFFECT_* bits the pipeline may meet (others are compiled away) */
#define EMBER_SPEC_COUNT 6

// Effects a frame calls for: frameEffects() (render/frame_effects.h) decides
// them once, from the render settings and the loaded data, into
// FrameConstants.effects; shaders/lib/resources.glsl has_*() read that. A
// pipeline built without a bit (SPEC_EFFECTS) never runs that effect's code;
// with it, the frame's bit decides at run time (the general kernel has all).
#define EMBER_EFFECT_SCATTERING 1u
#define EMBER_EFFECT_EMISSION 2u
#define EMBER_EFFECT_ENVIRONMENT 4u
#define EMBER_EFFECT_ENVIRONMENT_MAP 8u
#define EMBER_EFFECT_VACUUM_EMISSION 16u  // emission where sigma_t = 0 (bricks flagged EMBER_BRICK_VACUUM_EMISSION)
#define EMBER_EFFECT_MOTION 32u          // the volume's transform keys move it over the shutter (scene/motion.h)
#define EMBER_EFFECT_VELOCITY 64u        // a velocity grid advects the field over the shutter (volume/motion/velocity_cells.h)
#define EMBER_EFFECT_PAGED_TABLES 128u   // brick headers or emission alias slots in more than one page (render/voxel_pages.h)
#define EMBER_EFFECTS_ALL 255u
#define EMBER_MOTION_MAX_KEYS 8          // volume.transform keys (gpu::MotionInfo)

// integrator.sampler (shared/path_sequence.h): a path's pairs from the padded,
// Owen-scrambled Sobol sequence, or every pair independent (plain Monte Carlo,
// for side-by-side comparisons).
#define EMBER_SAMPLER_SOBOL 0u
#define EMBER_SAMPLER_INDEPENDENT 1u

// integrator.replicates (shared/path_sequence.h): the independent
// randomisations of the sequence an error estimate compares. The film keeps
// replicate 0's luminance sum apart (FilmPixel.replicate0_sum), so it holds at
// most two; 1: one sequence, no error estimate.
#define EMBER_REPLICATES 2u

// integrator.residual_points (lib/emission.glsl, residual_estimate): on which
// segments the residual estimator integrates each brick by an antithetic pair of
// points instead of exactly over every lattice cell. AUTO is resolved on the host
// (Renderer: EVERYWHERE where the albedo reaches EMBER_RESIDUAL_POINTS_AUTO_ALBEDO
// in some channel, else AFTER_SCATTERING); the shaders see the other three.
#define EMBER_RESIDUAL_POINTS_NEVER 0u
#define EMBER_RESIDUAL_POINTS_AFTER_SCATTERING 1u  // every segment but the camera's (FNEE segments included)
#define EMBER_RESIDUAL_POINTS_EVERYWHERE 2u
#define EMBER_RESIDUAL_POINTS_AUTO 3u
#define EMBER_RESIDUAL_POINTS_AUTO_ALBEDO 0.25

// Techniques at scattering vertices (estimators.md, "Next-event techniques").
#define EMBER_TECHNIQUE_PT 0       // phase sampling only
#define EMBER_TECHNIQUE_NEE 1      // + emission sampling, ratio-tracked transmittance, MIS
#define EMBER_TECHNIQUE_NEE_RR 2   // + emission sampling, delta-tracked (0/1) transmittance, MIS
#define EMBER_TECHNIQUE_FNEE 3     // + forward NEE: direction ~ p_e, emission integrated along a delta-tracked segment, MIS
#define EMBER_TECHNIQUE_FNEE_CONNECTED 4  // one ray per vertex: direction from c p_ph + (1-c) p_e, the segment continues the path

// Share of phase sampling in fnee-connected's mixture; bounds the throughput gain by 1/c.
#define EMBER_FNEE_CONNECTED_PHASE_FRACTION 0.5

#define EMBER_FILTER_NEAREST 0
#define EMBER_FILTER_TRILINEAR 1

#define EMBER_STORAGE_FLOAT 0
#define EMBER_STORAGE_U16 1
#define EMBER_STORAGE_U8 2

#define EMBER_ESTIMATOR_POINT 0
#define EMBER_ESTIMATOR_LINE 1
#define EMBER_ESTIMATOR_COMBINED 2
#define EMBER_ESTIMATOR_EXACT 3     // no random decisions: closed form / quadrature along the whole ray (non-scattering volumes only)

// Weight u(s) of the combined estimator (estimators.md, "combined").
#define EMBER_WEIGHT_MAJORANT 0 // u = 1 - exp(-int_s^d sigma_bar)
#define EMBER_WEIGHT_LOCAL 1    // u = 1 - exp(-sigma_t(s) h)
#define EMBER_WEIGHT_RESIDUAL 2 // residual form, g = L~ (coarse emission-only radiance beyond s)

#define EMBER_PROJECTION_PERSPECTIVE 0
#define EMBER_PROJECTION_ORTHOGRAPHIC 1

// BrickHeader.voxel_block of a brick that has no voxel storage (empty or constant).
#define EMBER_BRICK_NO_VOXELS 0xFFFFFFFFu
// Bit of BrickHeader.active_box[filter]: the brick's region holds emission where
// filtered sigma_t is 0 (no collision can happen there), so the point estimator
// and the majorant-weighted combined one must collect it by the line integral.
#define EMBER_BRICK_VACUUM_EMISSION (1u << 30u)
#define EMBER_BRICK_SIZE 8
#define EMBER_BRICK_VOXELS 512
// A brick's stored block: voxels 8b-1 .. 8b+8 per axis (its own 8 and an apron
// of one voxel each side), every voxel its region's trilinear lookups read, so a
// lookup needs one brick header and no neighbour (docs/design.md, "Bricks with an apron").
#define EMBER_BRICK_APRON_SIZE 10
#define EMBER_BRICK_APRON_VOXELS 1000
// Channels stored per brick: sigma_t, k_e.r, k_e.g, k_e.b.
#define EMBER_CHANNELS 4

#endif

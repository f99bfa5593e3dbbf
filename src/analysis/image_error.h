// How far an image is from the truth, in one number, as `render --target-error`
// stops on and reports it (docs/design.md "Rendering to an accuracy"): the
// relative RMS error of the luminance,
//
//   e(A; R) = sqrt( mean over pixels of ((Y(A) - Y(R)) / (Y(R) + f))^2 ),
//
// with f = kErrorFloor times the mean luminance of R (so black background
// pixels, whose relative error is meaningless, weigh as dim ones do). Against
// a reference R it is the true error; without one it is estimated from the
// render itself.
#pragma once
#include "render/image.h"

namespace ember {

inline constexpr double kErrorFloor = 0.05;

// The luminance the norm weighs (Rec. 709).
inline double errorLuminance(glm::vec3 c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }
// The floor f of the norm for reference R: kErrorFloor times its mean luminance.
double errorFloor(const Image& reference);

// e(image; reference): the true relative error against a reference. Throws InputError when the sizes differ.
double relativeError(const Image& image, const Image& reference);

// The estimated relative error of `full` (n samples) from `half`, the image of
// its first n/2 samples: half - full is half the difference of two
// independent n/2-sample images, whose expected square per pixel is exactly
// the variance of the n-sample mean. Unlike the per-pixel standard errors it
// needs no variance estimate per pixel (unreliable with few samples and heavy
// tails): the realised differences are pooled over the whole image.
double halvesError(const Image& full, const Image& half);

// The same norm of the per-pixel standard errors (the film's sums of squares):
// e with |Y(A) - Y(R)| replaced by Y(stdError). 0 when the image has none.
double standardErrorNorm(const Image& image);

}  // namespace ember

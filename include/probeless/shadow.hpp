// Dynamic shadow detection (paper section 5): difference the current frame with
// the one lag (0.5 s) earlier, in colour and in disparity; pixels that darkened
// without a depth change are shadow candidates; candidates whose log-chromaticity
// moved towards blue, along the direction most candidates agree on, are verified.
//
// Why blue: a surface point of albedo a lit by sun and sky images as
// P_sun,c = k a_c (E_sky,c + E_sun,c) and, shadowed, P_shadow,c = k a_c E_sky,c.
// The ratio r_c = P_shadow,c / P_sun,c = E_sky,c / (E_sky,c + E_sun,c) is free of
// albedo and camera gain. The sky is bluer than the sun, so r_B > r_G (> r_R):
// the shift s = (dlog(R/G), dlog(B/G)) = (log(r_R/r_G), log(r_B/r_G)) points
// into dlog(B/G) > 0, and for every shadowed point of one frame it points the
// same way (geometry scales E_sun and E_sky, not their colours). A wet patch
// darkens all channels alike (|s| below noise); brightening or off-direction
// changes are not sun -> shadow transitions.
//
// The direction alone admits albedo changes that happen to move the same way
// (a walker's shoes on asphalt); a second vote, on the sun-to-sky colour ratio
// that every full shadow of a frame shares, rejects them, and a penumbra test
// keeps only pixels darkened like the full shadow around them (see
// ShadowConfig::ratio_tolerance, penumbra_fraction and docs/shadow.md).
#pragma once

#include "probeless/error.hpp"
#include "probeless/mat_pool.hpp"
#include "probeless/response.hpp"
#include "probeless/shadow_types.hpp"
#include "probeless/time.hpp"

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>

namespace probeless {

struct ShadowConfig {
  // Reference selection: the buffered frame closest to t - lag_s is used when it
  // lies within lag_tolerance_s of that time; otherwise the frame is skipped.
  double lag_s = 0.5;
  double lag_tolerance_s = 0.1;
  // Memory bound: at most this many frames are buffered. A frame is stored only
  // when it is at least (lag_s + lag_tolerance_s) / max_buffered_frames after the
  // last stored one, so a high frame rate does not evict the useful references.
  int max_buffered_frames = 16;
  // Noise is estimated on every subsample_step-th pixel in x and y.
  int subsample_step = 8;
  // Colour change: R+G+B darkened by more than this many robust sigmas of the
  // frame difference at that intensity (sigma(I) fitted per frame from the data).
  double intensity_k_sigma = 5.0;
  // Depth change: |d_now - d_ref| > max(disparity_k_sigma * robust sigma of the
  // disparity difference, min_disparity_change_px). A low k: a false depth change
  // only loses a candidate, a missed one lets the moving object through.
  double disparity_k_sigma = 2.5;
  double min_disparity_change_px = 0.05;
  // Hysteresis: a depth change counts as the moving object only when it is
  // connected (through depth changes) to one beyond this many pixels, or to a
  // valid <-> invalid change (0 = off: every change beyond the threshold).
  double strong_disparity_change_px = 1.5;
  // The robust sigma of the disparity difference is this quantile of |dd| over
  // the subsample divided by the quantile's half-normal value (0.5 = the MAD).
  // Stereo output is quantised and heavy tailed; its MAD is one quantum and
  // flags ~7 % of a static surface as moving (see docs/shadow.md).
  double disparity_noise_quantile = 0.5;
  // Grey rejection, per neighbourhood: the mean chromaticity shift s of the
  // candidates in the (2 grey_region_radius_px + 1)^2 box around a candidate
  // must satisfy |mean s|^2 >= max(grey_k_sigma^2 * mean noise variance / N,
  // min_chroma_shift^2) with N >= min_region_candidates candidates in the box;
  // else the candidate darkened alike in every channel (wet ground), or too
  // alone to tell (log units). The noise variance per candidate is the one
  // measured on static pixels plus its own quantisation.
  double grey_k_sigma = 4.0;
  double min_chroma_shift = 0.03;
  int grey_region_radius_px = 3;
  int min_region_candidates = 5;
  // Direction vote: histogram of atan2(s_B, s_R) in vote_bins bins over 360 deg;
  // a window of +-angle_tolerance_deg is slid over the blue half-plane
  // (s_B > 0); accepted pixels lie within angle_tolerance_deg of the winner.
  int vote_bins = 72;
  double angle_tolerance_deg = 60.0;
  // Fewer supporting votes than this: no direction, nothing verified.
  int min_votes = 30;
  // Sun/sky colour-ratio vote (sun_sky_ratio_vote.hpp): the candidates along
  // the winning direction vote for q = (log(y_R/y_G), log(y_B/y_G)),
  // y_c = lit_c / shadow_c - 1, which all full shadows of a frame share. Any
  // candidate within max(ratio_tolerance, ratio_noise_k * its noise) of the mode
  // in both components is accepted, whatever its direction; the noise of q is
  // the chromaticity noise / (1 - r), r the pixel's largest channel ratio.
  // 0 tolerance = off (the direction test alone decides).
  double ratio_tolerance = 0.35;
  double ratio_noise_k = 3.0;
  // Penumbra: an accepted pixel must have darkened (1 - I_now / I_lit) by at
  // least penumbra_fraction of the most any accepted pixel within
  // penumbra_radius_px (square window) did: the sun is at most half hidden
  // there, and the estimator's model is full shadow (0 fraction = off).
  int penumbra_radius_px = 3;
  double penumbra_fraction = 0.5;
  // Cleaning: a verified pixel with fewer than this many verified 8-neighbours
  // is dropped (0 = no cleaning). On the courtyard demo 4 raises precision from
  // 0.88 to 0.98 for 0.01 of recall: isolated verified pixels are noise on edges.
  int min_verified_neighbours = 4;
  // Umbra test, per frame, after the cleaning: a sun's shadow is an umbra, as
  // dark on a surface as the sun's share of its light and uniformly so; the
  // sky a moving object hides from the ground next to it (an overcast sky's
  // only "shadow") darkens it by a share that falls off with the distance. The
  // frame's verified pixels are kept when at least umbra_min_share of them
  // darkened (1 - I_now / I_lit) by umbra_relative_depth x their
  // umbra_quantile or more; else they are all rejected as no_umbra.
  // Relative, so a weak sun's uniformly faint umbra passes. 0 = off.
  // Measured on the public scenes (balanced): sunny frames 0.84-0.99 (median
  // 0.95), overcast frames 0.47-0.76 and one of 34 px at 0.88.
  double umbra_min_share = 0.8;
  double umbra_relative_depth = 0.7;
  double umbra_quantile = 0.95;
  // Moving-object margin: candidates within this many pixels of a depth change
  // are rejected as unusable (colour bleeding at the object's outline).
  int moving_margin_px = 0;
  // Candidates up to this many rows below a depth change are rejected as
  // unusable: where an object stands on a surface, its lowest pixels (feet,
  // wheels) have the surface's depth, and stereo cannot tell them from it.
  int moving_margin_below_px = 0;
  // The moving object's margin: the depth-change mask is opened (5x5) so the
  // sparse changes of stereo noise vanish and the object remains; a candidate
  // is rejected as unusable when more than moving_density_max of the pixels
  // within moving_density_radius_px of it (square window) are in that opened
  // mask. It removes the object's lowest parts (feet), which stereo noise lets
  // through the per-pixel depth test (0 radius = off).
  int moving_density_radius_px = 0;
  double moving_density_max = 0.2;
  // Diffuse-surface test (needs the right view): a candidate is
  // non_lambertian when log(now/lit) of R+G+B differs between the left pixel
  // and the right one at x - round(d) by more than view_k_sigma times the
  // difference's noise (the measured relative noise of the four values plus
  // their quantisation). The same right pixel is read in both frames, so the
  // texture cancels; 5 sigma loses ~6e-7 of a diffuse surface's pixels to
  // Gaussian noise. 0 = off. Saturated candidates are non_lambertian always.
  double view_k_sigma = 5.0;
};

// Throws InputError when a field is out of range (names the field).
void validate(const ShadowConfig& config);

// Differencing shadow detector with a bounded, time-indexed frame buffer.
// Not thread-safe; one instance per camera.
class ShadowDetector {
 public:
  // buffers: where the result's maps (verified, moving, candidates,
  // classification) come from, zeroed: a buffer again once no one holds the
  // result that had it, instead of mapping and zeroing 1.2 MB a frame at
  // 640x480. The pipeline passes the pool its frames' maps come from; null:
  // the detector keeps a pool of its own.
  explicit ShadowDetector(ShadowConfig config = {}, std::shared_ptr<MatPool> buffers = nullptr);
  ~ShadowDetector();
  ShadowDetector(ShadowDetector&&) noexcept;
  ShadowDetector& operator=(ShadowDetector&&) noexcept;

  // Compares the frame at t (linear image from linearise(), disparity CV_32F in
  // px with NaN = invalid, same size) with the buffered frame nearest t - lag,
  // then buffers it. A time not after the last buffered frame, or a size change,
  // empties the buffer first (reported in skip_reason). Throws InputError on
  // wrong types or sizes of the inputs themselves. The buffered frame shares
  // the images (image, disparity, right) with the caller instead of copying
  // them: do not write into them after the call (each frame needs buffers of
  // its own, as linearise() and the stereo matcher give it).
  //
  // static_disparity (optional, CV_32FC1 of the same size, NaN = unknown): the
  // static scene's disparity from a background model. When given, the moving
  // object is where the current disparity departs from it, not from the
  // reference frame's: pixels that the object covered only in the reference
  // frame (and the stereo fattening of its outline there, ~10 px) show the
  // static surface now and are not lost as "moving".
  //
  // right (optional): the rectified right view at t, of the image's size,
  // encoded as the left one was (CV_8UC3 / CV_16UC3 in image.response) or
  // linear (CV_32FC3). When given for both frames, a candidate whose darkening
  // differs between the views beyond noise (the right pixel at x - d) is not
  // a diffuse surface and is rejected as non_lambertian (view_k_sigma).
  //
  // exposure (optional, > 0): the camera's relative exposure for this frame
  // (relative_exposure(), frame.hpp). When this frame and the reference both
  // have one, their ratio is the gain (all channels) instead of the estimate.
  ShadowFrameResult process(TimePoint t, std::int64_t index, const LinearImage& image,
                            const cv::Mat& disparity, const cv::Mat& static_disparity = {},
                            const cv::Mat& right = {}, std::optional<double> exposure = std::nullopt);

  // Forgets all buffered frames (call when the camera pose changes).
  void reset();
  std::size_t buffered_frames() const;
  const ShadowConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Writes <dir>/shadow_NNNNNN_{verified,moving,candidates,classes}.png (NNNNNN =
// index): the three masks and a colour-coded classification (BGR on disk):
// verified green, moving grey, grey-rejected cyan, off-direction red,
// brightened yellow, unusable magenta, isolated blue, unchanged black,
// off-ratio orange, penumbra purple, no umbra brown, non-Lambertian pink.
// Creates dir. Throws InputError when a file cannot be written.
void write_debug_images(const ShadowFrameResult& result, const std::filesystem::path& dir,
                        std::int64_t index);

// Pooled mask scores over frames, for `probeless eval`.
struct ShadowMaskScores {
  std::int64_t true_positives = 0;
  std::int64_t false_positives = 0;
  std::int64_t false_negatives = 0;
  std::int64_t wet_pixels = 0;           // truth/wet pixels seen
  std::int64_t wet_false_positives = 0;  // of those, marked verified
  // Truth shadow pixels that were not verified, by the class the detector gave
  // them (index = ShadowPixelClass): where the recall goes. Filled by add()
  // when a classification map is passed.
  std::array<std::int64_t, kShadowPixelClassCount> missed_by_class{};
  // NaN when undefined (nothing predicted / nothing true / no wet pixels).
  double precision() const;
  double recall() const;
  double wet_false_positive_rate() const;
};

class ShadowMaskAccumulator {
 public:
  // verified and truth: CV_8UC1 of one size, nonzero = set. Pixels where
  // `exclude` (optional, same size) is nonzero are not scored.
  // `classification` (optional, CV_8UC1 ShadowPixelClass) fills missed_by_class.
  void add(const cv::Mat& verified, const cv::Mat& truth, const cv::Mat& exclude = {},
           const cv::Mat& classification = {});
  // Counts truth/wet pixels and those of them marked verified.
  void add_wet(const cv::Mat& verified, const cv::Mat& wet);
  const ShadowMaskScores& scores() const { return scores_; }

 private:
  ShadowMaskScores scores_;
};

// Fraction of wet pixels marked verified, for one frame (NaN if no wet pixel).
double wet_false_positive_rate(const cv::Mat& verified, const cv::Mat& wet);

}  // namespace probeless

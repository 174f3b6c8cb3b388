#include "blue_shift_vote.hpp"
#include "colour_change.hpp"
#include "depth_change.hpp"
#include "frame_history.hpp"
#include "noise_estimate.hpp"
#include "point_box_sums.hpp"
#include "probeless/shadow.hpp"
#include "quantisation_noise.hpp"
#include "sun_sky_ratio_vote.hpp"
#include "view_consistency.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <sstream>

namespace probeless {

namespace {

const char* const kWhere = "shadow detector";

struct Candidate {
  int x, y;
  cv::Vec2f shift;        // (dlog(R/G), dlog(B/G)) from lit to shadow
  cv::Vec2f ratio;        // sun/sky colour-ratio point (sun_sky_ratio_vote.hpp)
  float ratio_tolerance;  // how far from the mode its ratio may lie (noise included)
  float darkening;        // 1 - I_now / I_lit
  float shift_var;        // noise variance of one component of `shift` (measured + quantisation)
  // Votes in the direction and ratio votes; false where the moving object
  // above it in its column is too close in depth to the surface there for
  // stereo to tell them apart (see contact_ambiguous): such a candidate is
  // tested against the frame's votes but does not cast one.
  bool votes = true;
  bool views_disagree = false;  // darkened unlike in the right view (views_disagree_at)
};

// Where an object stands on a surface (a walker's legs and feet on the
// ground), its lowest part is at about the depth of the surface behind it in
// the image: the object's disparity is about that of its lowest pixel that
// stereo did tell from the surface (the object pixel nearest above, in the
// same column), and the surface's rises or falls away from the contact. Where
// the two differ by less than the strong depth change, the one at which a
// change is taken as certain, stereo cannot say which of them the pixel shows
// (a coarse matcher blends a leg into the ground there), so the pixel's colour
// change may be the object's own. `object_d` NaN: no object above.
bool contact_ambiguous(float object_d, float surface_d, float strong_thr) {
  return std::isfinite(object_d) && std::isfinite(surface_d) && std::abs(object_d - surface_d) < strong_thr;
}

std::string frame_label(std::int64_t index) { return "frame " + std::to_string(index) + ": "; }

// The candidates' bounding box grown by `margin` px, within the image: the
// neighbourhood tests map only this part of the frame (shadows cover little of it).
cv::Rect candidate_bounds(const std::vector<Candidate>& candidates, int margin, cv::Size image) {
  int x0 = image.width, y0 = image.height, x1 = -1, y1 = -1;
  for (const Candidate& c : candidates)
    x0 = std::min(x0, c.x), y0 = std::min(y0, c.y), x1 = std::max(x1, c.x), y1 = std::max(y1, c.y);
  return cv::Rect(cv::Point(x0 - margin, y0 - margin), cv::Point(x1 + margin + 1, y1 + margin + 1)) &
         cv::Rect(cv::Point(0, 0), image);
}

// A zeroed CV_8UC1 map of `size` in a buffer no one else holds.
cv::Mat zeroed_map(MatPool& buffers, cv::Size size) {
  cv::Mat m = buffers.take(size, CV_8UC1);
  m.setTo(0);
  return m;
}

// `map` as a zeroed CV_8UC1 map of `size`, where only the pixels in `set`
// (indices y * cols + x) can be nonzero: those are zeroed again and `set`
// emptied, at the cost of the few pixels marked (a moving object, the
// candidates whose views disagree), not of the frame's 300 k. A map of
// another size or type, or a new one, is zeroed whole.
void rezero(cv::Mat& map, std::vector<int>& set, cv::Size size) {
  if (map.size() != size || map.type() != CV_8UC1 || !map.isContinuous()) {
    map.create(size, CV_8UC1);
    map.setTo(0);
  } else {
    std::uint8_t* p = map.ptr<std::uint8_t>(0);
    for (const int i : set) p[i] = 0;
  }
  set.clear();
}

// The detector's own pool when none is given: the maps of the result being
// made, of the one the caller still holds and of one in between.
constexpr std::size_t kOwnBuffers = 12;

void check_inputs(std::int64_t index, const LinearImage& image, const cv::Mat& disparity) {
  const std::string at = frame_label(index);
  if (image.rgb.empty() || image.rgb.type() != CV_32FC3)
    throw InputError(kWhere, 0, at + "linear image must be a non-empty CV_32FC3 (see linearise())");
  if (image.flags.type() != CV_8UC1 || image.flags.size() != image.rgb.size())
    throw InputError(kWhere, 0, at + "flag map must be CV_8UC1 of the image's size");
  if (disparity.type() != CV_32FC1 || disparity.size() != image.rgb.size())
    throw InputError(kWhere, 0, at + "disparity must be CV_32FC1 of the image's size (NaN = invalid)");
}

}  // namespace

void validate(const ShadowConfig& c) {
  auto require = [](bool ok, const char* field, const char* rule) {
    if (!ok) throw InputError("shadow config", 0, std::string(field) + " " + rule);
  };
  require(std::isfinite(c.lag_s) && c.lag_s > 0, "lag_s", "must be > 0");
  require(std::isfinite(c.lag_tolerance_s) && c.lag_tolerance_s >= 0 && c.lag_tolerance_s < c.lag_s,
          "lag_tolerance_s", "must be in [0, lag_s)");
  require(c.max_buffered_frames >= 1 && c.max_buffered_frames <= 1024, "max_buffered_frames",
          "must be in [1, 1024]");
  require(c.subsample_step >= 1 && c.subsample_step <= 64, "subsample_step", "must be in [1, 64]");
  require(std::isfinite(c.intensity_k_sigma) && c.intensity_k_sigma > 0, "intensity_k_sigma", "must be > 0");
  require(std::isfinite(c.disparity_k_sigma) && c.disparity_k_sigma > 0, "disparity_k_sigma", "must be > 0");
  require(std::isfinite(c.strong_disparity_change_px) && c.strong_disparity_change_px >= 0,
          "strong_disparity_change_px", "must be >= 0");
  require(std::isfinite(c.min_disparity_change_px) && c.min_disparity_change_px >= 0,
          "min_disparity_change_px", "must be >= 0");
  require(std::isfinite(c.grey_k_sigma) && c.grey_k_sigma >= 0, "grey_k_sigma", "must be >= 0");
  require(std::isfinite(c.min_chroma_shift) && c.min_chroma_shift >= 0, "min_chroma_shift", "must be >= 0");
  require(c.grey_region_radius_px >= 0 && c.grey_region_radius_px <= 32, "grey_region_radius_px",
          "must be in [0, 32]");
  require(c.min_region_candidates >= 1, "min_region_candidates", "must be >= 1");
  require(c.vote_bins >= 8 && c.vote_bins <= 3600, "vote_bins", "must be in [8, 3600]");
  require(std::isfinite(c.angle_tolerance_deg) && c.angle_tolerance_deg > 0 && c.angle_tolerance_deg < 90,
          "angle_tolerance_deg", "must be in (0, 90)");
  require(c.min_votes >= 1, "min_votes", "must be >= 1");
  require(std::isfinite(c.ratio_tolerance) && c.ratio_tolerance >= 0, "ratio_tolerance", "must be >= 0");
  require(std::isfinite(c.ratio_noise_k) && c.ratio_noise_k >= 0, "ratio_noise_k", "must be >= 0");
  require(c.penumbra_radius_px >= 1 && c.penumbra_radius_px <= 32, "penumbra_radius_px",
          "must be in [1, 32]");
  require(std::isfinite(c.penumbra_fraction) && c.penumbra_fraction >= 0 && c.penumbra_fraction < 1,
          "penumbra_fraction", "must be in [0, 1)");
  require(std::isfinite(c.umbra_min_share) && c.umbra_min_share >= 0 && c.umbra_min_share <= 1,
          "umbra_min_share", "must be in [0, 1]");
  require(std::isfinite(c.umbra_relative_depth) && c.umbra_relative_depth > 0 && c.umbra_relative_depth <= 1,
          "umbra_relative_depth", "must be in (0, 1]");
  require(std::isfinite(c.umbra_quantile) && c.umbra_quantile >= 0.5 && c.umbra_quantile <= 1,
          "umbra_quantile", "must be in [0.5, 1]");
  require(c.min_verified_neighbours >= 0 && c.min_verified_neighbours <= 8, "min_verified_neighbours",
          "must be in [0, 8]");
  require(std::isfinite(c.disparity_noise_quantile) && c.disparity_noise_quantile >= 0.5 &&
              c.disparity_noise_quantile <= 0.99,
          "disparity_noise_quantile", "must be in [0.5, 0.99]");
  require(c.moving_density_radius_px >= 0 && c.moving_density_radius_px <= 32, "moving_density_radius_px",
          "must be in [0, 32]");
  require(std::isfinite(c.moving_density_max) && c.moving_density_max >= 0 && c.moving_density_max <= 1,
          "moving_density_max", "must be in [0, 1]");
  require(c.moving_margin_px >= 0 && c.moving_margin_px <= 32, "moving_margin_px", "must be in [0, 32]");
  require(std::isfinite(c.view_k_sigma) && c.view_k_sigma >= 0, "view_k_sigma", "must be >= 0");
  require(c.moving_margin_below_px >= 0 && c.moving_margin_below_px <= 32, "moving_margin_below_px",
          "must be in [0, 32]");
}

struct ShadowDetector::Impl {
  Impl(const ShadowConfig& c, std::shared_ptr<MatPool> pool)
      : config(c),
        history(c.lag_s + c.lag_tolerance_s, c.max_buffered_frames,
                (c.lag_s + c.lag_tolerance_s) / c.max_buffered_frames),
        buffers(pool ? std::move(pool) : std::make_shared<MatPool>(kOwnBuffers)) {}

  ShadowConfig config;
  shadow::FrameHistory history;
  std::shared_ptr<MatPool> buffers;  // the result maps' buffers
  shadow::NoiseScratch scratch;
  shadow::QuantisationNoise quantisation;
  std::vector<Candidate> candidates;  // non-grey candidates awaiting the vote
  std::vector<cv::Vec2f> votes;
  std::vector<int> histogram;
  std::vector<float> vote_scratch;
  std::vector<int> vote_integral;             // the ratio vote's summed-area table
  std::vector<std::uint8_t> along_direction;  // per candidate: passed the direction test
  cv::Mat darkening, darkest_near;            // CV_32F, the penumbra test's maps

  void compare(const shadow::StoredFrame& ref, const LinearImage& image, const cv::Mat& disparity,
               const cv::Mat& static_disparity, const cv::Mat& right, ShadowFrameResult& out,
               std::optional<double> exposure);
  void classify_pixels(const shadow::StoredFrame& ref, const LinearImage& image, const cv::Mat& disparity,
                       const shadow::NoiseEstimate& noise, ShadowFrameResult& out);
  // Candidates for which `unusable` holds leave the list and are marked
  // unusable (counts, candidate mask and classification follow).
  template <typename Predicate>
  void reject_unusable(ShadowFrameResult& out, Predicate unusable);
  // An object pixel of the row scan at (column, y): the column's lowest
  // object disparity so far, and a row whose colour joins the column's mean
  // only if a candidate below ever asks for it (object_chroma_at): most
  // object pixels have none below them that is contact-ambiguous, and the
  // mean's two logarithms per pixel were a tenth of the stage.
  void note_object(std::size_t column, int y, float disparity) {
    object_above[column] = disparity;
    object_pending[column].push_back(y);
  }
  // The column's object chromaticity as a running mean over about its last
  // four object rows (one pixel is noisy), the pending rows folded in in row
  // order: the same value as folding each one as the scan passed it.
  const cv::Vec2f& object_chroma_at(std::size_t column, const cv::Mat& rgb) {
    cv::Vec2f& mean = object_chroma[column];
    for (const int y : object_pending[column]) {
      const cv::Vec3f& v = rgb.at<cv::Vec3f>(y, static_cast<int>(column));
      if (!(v[0] > 0 && v[1] > 0 && v[2] > 0)) continue;
      const cv::Vec2f chroma(std::log(v[0] / v[1]), std::log(v[2] / v[1]));
      mean = std::isfinite(mean[0]) ? 0.75f * mean + 0.25f * chroma : chroma;
    }
    object_pending[column].clear();
    return mean;
  }
  // The diffuse-surface test (view_consistency.hpp) of a candidate at (x, y)
  // with disparity d; false when either frame has no right view.
  bool views_disagree_at(int x, int y, float d, const cv::Vec3f& now, const cv::Vec3f& lit,
                         const shadow::NoiseEstimate& noise);
  float row_max_now = -1, row_max_ref = -1;  // the current row's largest disparity per frame; -1 unknown
  const float* row_disp_now = nullptr;
  const float* row_disp_ref = nullptr;
  // Candidates whose views disagree, in a region of such: not a diffuse surface.
  void reject_non_lambertian(ShadowFrameResult& out);
  cv::Mat disagree;                    // CV_8UC1, 1 = a candidate whose views disagree
  std::vector<int> disagree_pixels;    // its nonzero pixels (y * cols + x), zeroed again next frame
  const cv::Mat* now_rgb = nullptr;    // this frame's linear image, during compare()
  const cv::Mat* right_now = nullptr;  // this frame's right view, during compare()
  const cv::Mat* right_ref = nullptr;  // the reference frame's
  cv::Vec3f view_gain{1, 1, 1};
  shadow::RightView right_view;
  void reject_near_moving(ShadowFrameResult& out);
  void reject_grey_regions(ShadowFrameResult& out);
  std::vector<shadow::BoxPoint> box_points;  // reject_grey_regions' work buffers
  std::vector<cv::Vec4d> small_sums, wide_sums;
  std::vector<std::uint8_t> need_wide;
  shadow::BoxSumScratch box_scratch;
  void reject_in_dense_moving(ShadowFrameResult& out);
  // The pass over the disparities (depth change and the moving object),
  // then the pass over the colours that classifies the changed pixels row by
  // row (classify_pixels).
  void mark_depth_changes(const cv::Mat& disparity, const shadow::NoiseEstimate& noise);
  void classify_darkened(int x, int y, std::uint8_t f, float dn, bool depth_known,
                         const shadow::StoredFrame& ref, const LinearImage& image,
                         const shadow::NoiseEstimate& noise, ShadowFrameResult& out);
  Candidate make_candidate(int x, int y, const cv::Vec3f& now, const cv::Vec3f& lit, const cv::Vec3f& ref_px,
                           float dn, const shadow::NoiseEstimate& noise);
  cv::Mat weak_change;                 // CV_8UC1, 255 = a weak depth change
  std::vector<std::uint8_t> row_code;  // the current row's shadow::ColourChange per pixel
  std::vector<int> seeds;              // the strong depth changes, then the flood's stack
  cv::Mat object;                      // CV_8UC1, 255 = depth change of the moving object
  std::vector<int> object_pixels;      // its nonzero pixels (y * cols + x), zeroed again next frame
  cv::Mat surface;  // the disparity the current one is compared with (static scene's or reference's)
  // Per column, the lowest object pixels seen so far in the row scan: their
  // disparity and their current log-chromaticity (log R/G, log B/G), averaged
  // down the column over the last few object rows (one pixel is noisy).
  std::vector<float> object_above;
  std::vector<cv::Vec2f> object_chroma;
  std::vector<std::vector<int>> object_pending;  // per column, rows not yet in object_chroma
  cv::Mat moving_open;                           // CV_8UC1, the moving mask after an opening
  cv::Mat moving_integral;                       // CV_32S (rows + 1) x (cols + 1), reused
  void verify(ShadowFrameResult& out, const cv::Vec3f& gain, const shadow::StoredFrame& ref,
              const LinearImage& image);
  void accept_by_ratio(ShadowFrameResult& out, const shadow::VoteResult& direction);
  void reject_penumbra(ShadowFrameResult& out);
  void reject_isolated(ShadowFrameResult& out);
  cv::Mat verified_before;  // reject_isolated's copy of the verified mask
  void reject_without_umbra(ShadowFrameResult& out);
  std::vector<float> darkening_buf;
  template <typename Predicate>
  void drop_verified(ShadowFrameResult& out, ShadowPixelClass why, std::int64_t& counter, Predicate drop);
};

ShadowDetector::ShadowDetector(ShadowConfig config, std::shared_ptr<MatPool> buffers) {
  validate(config);
  impl_ = std::make_unique<Impl>(config, std::move(buffers));
}
ShadowDetector::~ShadowDetector() = default;
ShadowDetector::ShadowDetector(ShadowDetector&&) noexcept = default;
ShadowDetector& ShadowDetector::operator=(ShadowDetector&&) noexcept = default;

void ShadowDetector::reset() { impl_->history.clear(); }
std::size_t ShadowDetector::buffered_frames() const { return impl_->history.size(); }
const ShadowConfig& ShadowDetector::config() const { return impl_->config; }

ShadowFrameResult ShadowDetector::process(TimePoint t, std::int64_t index, const LinearImage& image,
                                          const cv::Mat& disparity, const cv::Mat& static_disparity,
                                          const cv::Mat& right, std::optional<double> exposure) {
  check_inputs(index, image, disparity);
  if (!right.empty()) {
    if (right.size() != image.rgb.size())
      throw InputError(kWhere, 0, frame_label(index) + "right image must have the left image's size");
    impl_->right_view.configure(right, image.response);  // throws on a wrong type
  }
  if (!static_disparity.empty() &&
      (static_disparity.type() != CV_32FC1 || static_disparity.size() != disparity.size()))
    throw InputError(
        kWhere, 0,
        frame_label(index) + "static disparity must be CV_32FC1 of the image's size (NaN = unknown)");
  Impl& d = *impl_;
  ShadowFrameResult out;
  out.t = t;
  out.index = index;
  std::string note;
  if (d.history.size() > 0 && d.history.frame_size() != image.rgb.size()) {
    d.history.clear();
    note = "image size changed; buffer emptied. ";
  }
  if (const auto newest = d.history.newest_t(); newest && !(*newest < t)) {
    d.history.clear();
    note += "time not after the last buffered frame; buffer emptied. ";
  }
  const auto lag =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(d.config.lag_s));
  const shadow::StoredFrame* ref = d.history.nearest(t - lag, d.config.lag_tolerance_s);
  if (ref == nullptr) {
    std::ostringstream why;
    why << note << "no buffered frame within " << d.config.lag_tolerance_s << " s of t - " << d.config.lag_s
        << " s (" << d.history.size() << " buffered)";
    out.skip_reason = why.str();
  } else {
    d.compare(*ref, image, disparity, static_disparity, right, out, exposure);
  }
  d.history.store(t, index, image.rgb, image.flags, disparity, right, exposure);
  return out;
}

void ShadowDetector::Impl::compare(const shadow::StoredFrame& ref, const LinearImage& image,
                                   const cv::Mat& disparity, const cv::Mat& static_disparity,
                                   const cv::Mat& right, ShadowFrameResult& out,
                                   std::optional<double> exposure) {
  // The right views take part only when both frames have one of one type.
  const bool views =
      config.view_k_sigma > 0 && !right.empty() && !ref.right.empty() && ref.right.type() == right.type();
  now_rgb = &image.rgb;
  right_now = views ? &right : nullptr;
  right_ref = views ? &ref.right : nullptr;
  out.compared = true;
  out.reference_t = ref.t;
  out.reference_index = ref.index;
  shadow::NoiseConfig nc;
  nc.subsample_step = config.subsample_step;
  nc.disparity_k_sigma = config.disparity_k_sigma;
  nc.min_disparity_change_px = config.min_disparity_change_px;
  nc.disparity_noise_quantile = config.disparity_noise_quantile;
  const std::optional<float> known_gain =
      exposure && ref.exposure ? std::optional<float>(*exposure / *ref.exposure) : std::nullopt;
  const shadow::NoiseEstimate noise = shadow::estimate_noise(
      image.rgb, image.flags, disparity, ref.rgb, ref.flags, ref.disparity, nc, scratch, known_gain);
  out.gain = cv::Vec3d(noise.gain[0], noise.gain[1], noise.gain[2]);
  out.disparity_threshold_px = noise.disparity_threshold_px;
  out.chroma_noise = noise.chroma_sigma;
  out.intensity_noise_rel = noise.intensity_noise_rel;

  const cv::Size size = image.rgb.size();
  out.verified = zeroed_map(*buffers, size);
  out.moving = zeroed_map(*buffers, size);
  out.candidates = zeroed_map(*buffers, size);
  out.classification = zeroed_map(*buffers, size);
  surface = static_disparity.empty() ? ref.disparity : static_disparity;
  mark_depth_changes(disparity, noise);
  quantisation.configure(image.response, image.full_scale);
  view_gain = noise.gain;
  if (right_now != nullptr) rezero(disagree, disagree_pixels, size);
  classify_pixels(ref, image, disparity, noise, out);
  if (right_now != nullptr) reject_non_lambertian(out);
  reject_grey_regions(out);
  if (config.moving_margin_px > 0 || config.moving_margin_below_px > 0) reject_near_moving(out);
  if (config.moving_density_radius_px > 0) reject_in_dense_moving(out);
  verify(out, noise.gain, ref, image);
}

// The pass over the disparities: the depth change (depth_change.hpp) of
// every pixel against `surface`, then the moving object by hysteresis. It
// comes first so that the colour pass can classify each row as it reads it.
void ShadowDetector::Impl::mark_depth_changes(const cv::Mat& disparity, const shadow::NoiseEstimate& noise) {
  const cv::Size size = disparity.size();
  const float weak_thr = noise.disparity_threshold_px;
  const float strong = static_cast<float>(config.strong_disparity_change_px);
  const shadow::DepthChangeThresholds t{weak_thr, std::max(weak_thr, strong), strong > 0};
  weak_change.create(size, CV_8UC1);
  seeds.clear();
  for (int y = 0; y < size.height; ++y)
    shadow::mark_depth_change_row(disparity.ptr<float>(y), surface.ptr<float>(y), size.width, t,
                                  weak_change.ptr<std::uint8_t>(y), y * size.width, seeds);
  // Hysteresis: the weak changes connected to a strong one are the object.
  if (!t.hysteresis) {
    object = weak_change;
    object_pixels.clear();
    return;
  }
  if (object.data == weak_change.data) object.release();  // it was the weak map itself: a map of its own
  rezero(object, object_pixels, size);
  shadow::grow_from_seeds(weak_change, seeds, object, &object_pixels);
}

namespace {

// The first x >= x in [x, cols) where a or b is nonzero, else cols; eight at
// a time, since most of a row has no change of either kind.
int next_marked(const std::uint8_t* a, const std::uint8_t* b, int x, int cols) {
  for (; x + 8 <= cols; x += 8) {
    std::uint64_t wa, wb;
    std::memcpy(&wa, a + x, 8);
    std::memcpy(&wb, b + x, 8);
    if ((wa | wb) != 0) break;
  }
  while (x < cols && (a[x] | b[x]) == 0) ++x;
  return x;
}

}  // namespace

// The pass over the colours, fused with the classes: per row, the colour
// change I_now - I_lit against k sigma(I_lit) (colour_change.hpp) as a code
// per pixel, then the classes and counts of the pixels with a code or a depth
// change, while the row's pixels are still in cache. Most pixels have
// neither. In row order: the moving object's pixels above a candidate, per
// column, are needed for it (contact_ambiguous).
void ShadowDetector::Impl::classify_pixels(const shadow::StoredFrame& ref, const LinearImage& image,
                                           const cv::Mat& disparity, const shadow::NoiseEstimate& noise,
                                           ShadowFrameResult& out) {
  candidates.clear();
  ShadowCounts& n = out.counts;
  using C = ShadowPixelClass;
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  object_above.assign(static_cast<std::size_t>(image.rgb.cols), kNaN);
  object_chroma.assign(static_cast<std::size_t>(image.rgb.cols), cv::Vec2f(kNaN, kNaN));
  object_pending.resize(static_cast<std::size_t>(image.rgb.cols));
  for (std::vector<int>& rows : object_pending) rows.clear();
  const int cols = image.rgb.cols;
  const float k = static_cast<float>(config.intensity_k_sigma);
  row_code.resize(static_cast<std::size_t>(cols));
  const shadow::UnchangedBound bound = shadow::unchanged_bound(noise, k);
  for (int y = 0; y < image.rgb.rows; ++y) {
    if (right_now != nullptr) {
      row_disp_now = disparity.ptr<float>(y);
      row_disp_ref = ref.disparity.ptr<float>(y);
      row_max_now = row_max_ref = -1;  // not known yet (views_disagree_at)
    }
    const auto* obj = object.ptr<std::uint8_t>(y);
    const auto* fn = image.flags.ptr<std::uint8_t>(y);
    const auto* fr = ref.flags.ptr<std::uint8_t>(y);
    shadow::colour_change_row(image.rgb.ptr<cv::Vec3f>(y), ref.rgb.ptr<cv::Vec3f>(y), fn, fr, cols,
                              noise.gain, k, noise, bound, row_code.data());
    const std::uint8_t* code = row_code.data();
    const float* dn = disparity.ptr<float>(y);
    const float* dr = ref.disparity.ptr<float>(y);
    auto* cls = out.classification.ptr<std::uint8_t>(y);
    for (int x = next_marked(code, obj, 0, cols); x < cols; x = next_marked(code, obj, x + 1, cols)) {
      const bool fin_n = std::isfinite(dn[x]), fin_r = std::isfinite(dr[x]);
      const bool depth_change = obj[x] != 0;
      if (depth_change) {
        if (fin_n) note_object(static_cast<std::size_t>(x), y, dn[x]);
        out.moving.at<std::uint8_t>(y, x) = 255;
        cls[x] = static_cast<std::uint8_t>(C::kMoving);
        ++n.moving;
      }
      const std::uint8_t f = fn[x] | fr[x];
      const bool usable = f == 0 && fin_n && fin_r;
      if (code[x] == shadow::kBrighter && !depth_change && usable) {
        ++n.brightened;
        cls[x] = static_cast<std::uint8_t>(C::kBrightened);
      }
      if (code[x] != shadow::kDarker) continue;
      ++n.changed;
      if (!depth_change) classify_darkened(x, y, f, dn[x], fin_n && fin_r, ref, image, noise, out);
    }
  }
}

// A darkened pixel without depth change: a candidate unless unusable; for a
// candidate, its chromaticity shift, noise and votes. f: both frames' flags;
// dn: this frame's disparity; depth_known: both frames' disparities finite.
void ShadowDetector::Impl::classify_darkened(int x, int y, std::uint8_t f, float dn, bool depth_known,
                                             const shadow::StoredFrame& ref, const LinearImage& image,
                                             const shadow::NoiseEstimate& noise, ShadowFrameResult& out) {
  ShadowCounts& n = out.counts;
  using C = ShadowPixelClass;
  std::uint8_t& cls = out.classification.at<std::uint8_t>(y, x);
  const cv::Vec3f& now = image.rgb.at<cv::Vec3f>(y, x);
  const cv::Vec3f& ref_px = ref.rgb.at<cv::Vec3f>(y, x);
  const cv::Vec3f g = noise.gain;
  const cv::Vec3f lit(g[0] * ref_px[0], g[1] * ref_px[1], g[2] * ref_px[2]);
  const bool usable = f == 0 && depth_known;
  const bool positive = now[0] > 0 && now[1] > 0 && now[2] > 0 && lit[0] > 0 && lit[1] > 0 && lit[2] > 0;
  // A clipped channel (a highlight, or the sun's reflection) has no ratio
  // a diffuse surface would give: a candidate, but not evidence.
  const bool saturated = (f & kPixelSaturated) != 0 && depth_known && positive;
  if (saturated) {
    ++n.candidates;
    out.candidates.at<std::uint8_t>(y, x) = 255;
    ++n.rejected_non_lambertian;
    cls = static_cast<std::uint8_t>(C::kNonLambertian);
    return;
  }
  if (!usable || !positive) {
    ++n.rejected_unusable;
    cls = static_cast<std::uint8_t>(C::kUnusable);
    return;
  }
  ++n.candidates;
  out.candidates.at<std::uint8_t>(y, x) = 255;
  if (now[0] >= lit[0] || now[1] >= lit[1] || now[2] >= lit[2]) {  // some r_c >= 1
    ++n.rejected_brightened;
    cls = static_cast<std::uint8_t>(C::kBrightened);
    return;
  }
  cls = static_cast<std::uint8_t>(C::kOffDirection);  // until the grey test and the votes say otherwise
  candidates.push_back(make_candidate(x, y, now, lit, ref_px, dn, noise));
}

// The candidate's shift s = (dlog(R/G), dlog(B/G)) from lit to now, its
// noise, whether its views disagree, whether it votes and its ratio point.
Candidate ShadowDetector::Impl::make_candidate(int x, int y, const cv::Vec3f& now, const cv::Vec3f& lit,
                                               const cv::Vec3f& ref_px, float dn,
                                               const shadow::NoiseEstimate& noise) {
  const float i_now = now[0] + now[1] + now[2];
  const float i_lit = lit[0] + lit[1] + lit[2];
  const float log_rg = std::log((now[1] * lit[0]) / (now[0] * lit[1]));  // -dlog(R/G)
  const float log_bg = std::log((now[2] * lit[1]) / (now[1] * lit[2]));  // dlog(B/G)
  const cv::Vec2f s(-log_rg, log_bg);
  // Per component: the noise measured on static pixels plus the rounding
  // of the four channel values each component is made of (independent
  // between the frames where the value changed; the static pixels, mostly
  // the same level in both frames, do not show it).
  const auto q = [&](const cv::Vec3f& v, int ch) { return quantisation.log_var(v[ch]); };
  const float var_q = 0.5f * (q(now, 0) + q(now, 2) + q(ref_px, 0) + q(ref_px, 2)) + q(now, 1) + q(ref_px, 1);
  const float chroma_var = noise.chroma_var(i_now, i_lit);  // two table indices: once per candidate
  Candidate c{x, y, s, {0, 0}, 0, 1.0f - i_now / i_lit, chroma_var + var_q};
  if (views_disagree_at(x, y, dn, now, lit, noise)) {
    c.views_disagree = true;
    disagree.at<std::uint8_t>(y, x) = 1;
    disagree_pixels.push_back(y * disagree.cols + x);
  }
  // At the contact, a pixel that looks more like the object above it than
  // like its own surface before (chromaticity distance), by more than its
  // noise can explain (grey_k_sigma sigmas of the squared distances' two
  // components), may be the object: it does not vote.
  const auto col = static_cast<std::size_t>(x);
  const float strong_thr =
      std::max(noise.disparity_threshold_px, static_cast<float>(config.strong_disparity_change_px));
  if (contact_ambiguous(object_above[col], surface.at<float>(y, x), strong_thr)) {
    const auto grey_k2 = static_cast<float>(config.grey_k_sigma * config.grey_k_sigma);
    const cv::Vec2f chroma(std::log(now[0] / now[1]), std::log(now[2] / now[1]));
    const cv::Vec2f to_object = chroma - object_chroma_at(col, *now_rgb);
    c.votes = !(s.dot(s) > to_object.dot(to_object) + 2.0f * grey_k2 * c.shift_var);
  }
  const float ratio_tol = static_cast<float>(config.ratio_tolerance);
  if (ratio_tol > 0 && shadow::sun_sky_ratio_point(lit, now, c.ratio)) {
    // d log(y_c) = -d log(r_c) / (1 - r_c): a weak shadow's ratio is noisy.
    const float r_max = std::max({now[0] / lit[0], now[1] / lit[1], now[2] / lit[2]});
    // Capped at 1 (a factor e either way): a ratio that uncertain says
    // nothing, and r_max -> 1 must not make the test accept anything.
    const float ratio_k = static_cast<float>(config.ratio_noise_k);
    c.ratio_tolerance =
        std::clamp(ratio_k * std::sqrt(chroma_var) / (1.0f - r_max), ratio_tol, std::max(ratio_tol, 1.0f));
  }
  return c;
}

namespace {

// Whether the surface point at x of a row (disparity d0) is hidden in the right
// view by something nearer: a pixel x' > x whose disparity is larger by
// x' - x - 0.5 or more lands on the same right pixel (or beyond it, nearer). Stereo's
// left-right check misses some of these at a moving object's outline.
// Only x' up to x + (row_max - row[x]) + 1 can do that.
bool hidden_in_right(const float* row, int cols, int x, float d0, float row_max) {
  if (!std::isfinite(d0)) return true;
  const int reach = std::min(cols - 1, x + static_cast<int>(row_max - d0) + 1);
  for (int xp = x + 1; xp <= reach; ++xp)
    if (row[xp] - d0 >= static_cast<float>(xp - x) - 0.5f) return true;  // NaN compares false
  return false;
}

}  // namespace

// The right pixel of the same surface point is at x - d (rectified views);
// it is read in both frames at that place (the depth did not change), with
// the left view's gain (the views share the exposure). Disparity is off by a
// fraction of a pixel, and at a shadow's edge that is the other side of the
// edge: the views disagree only when none of the right pixels x - d - 1,
// x - d, x - d + 1 agrees. The difference of the two log ratios has the
// variance of four R+G+B values: the measured relative two-frame noise at
// both intensities covers one view's pair, so twice that, plus each value's
// quantisation (sum_c (v_c / I)^2 var log v_c).
bool ShadowDetector::Impl::views_disagree_at(int x, int y, float d, const cv::Vec3f& now,
                                             const cv::Vec3f& lit, const shadow::NoiseEstimate& noise) {
  if (right_now == nullptr) return false;
  const auto sum = [](const cv::Vec3f& v) { return v[0] + v[1] + v[2]; };
  const auto q_var = [&](const cv::Vec3f& v) {
    const float total = sum(v);
    float var = 0;
    for (int c = 0; c < 3; ++c) var += (v[c] / total) * (v[c] / total) * quantisation.log_var(v[c]);
    return var;
  };
  const float i_now = sum(now), i_lit = sum(lit);
  const float left_var = noise.rel_var(i_now) + noise.rel_var(i_lit) + q_var(now) + q_var(lit);
  const int centre = x - static_cast<int>(std::lround(d));
  bool any = false;
  for (int xr = centre - 1; xr <= centre + 1; ++xr) {
    if (xr < 0 || xr >= right_now->cols) continue;
    const cv::Vec3f rn = right_view.linear_at(*right_now, xr, y);
    const cv::Vec3f rr = right_view.linear_at(*right_ref, xr, y);
    const cv::Vec3f rl(view_gain[0] * rr[0], view_gain[1] * rr[1], view_gain[2] * rr[2]);
    if (!(sum(rn) > 0 && sum(rl) > 0)) continue;
    if (!shadow::views_disagree({i_now, i_lit, sum(rn), sum(rl)}, left_var + q_var(rn) + q_var(rl),
                                static_cast<float>(config.view_k_sigma)))
      return false;
    any = true;
  }
  if (!any) return false;
  // Only for the few that disagree: whether the right view saw something
  // else there (no evidence then). The surface point's disparity is the
  // current one in both frames (its depth did not change; the reference's
  // own there may be an object's stereo fattening). The rows' largest
  // disparities, which bound the search, are found once per row.
  const int cols = right_now->cols;
  if (row_max_now < 0) {
    const auto finite_max = [cols](const float* row) {
      float m = 0;
      for (int i = 0; i < cols; ++i) m = row[i] > m ? row[i] : m;  // NaN compares false
      return m;
    };
    row_max_now = finite_max(row_disp_now);
    row_max_ref = finite_max(row_disp_ref);
  }
  return !hidden_in_right(row_disp_now, cols, x, d, row_max_now) &&
         !hidden_in_right(row_disp_ref, cols, x, d, row_max_ref);
}

// A glossy surface's reflection disagrees between the views over a region;
// a pixel on a shadow's edge, whose right pixel lies across the edge, or one
// that the right camera saw hidden without stereo saying so, disagrees alone
// or in a thin line. A disagreeing candidate is rejected as non_lambertian
// when at least min_verified_neighbours of its 8 neighbours disagree too (the
// rule the cleaning applies to verified pixels); the others stay candidates.
void ShadowDetector::Impl::reject_non_lambertian(ShadowFrameResult& out) {
  const int rows = disagree.rows, cols = disagree.cols;
  const int need = std::max(config.min_verified_neighbours, 1);
  std::size_t kept = 0;
  for (const Candidate& c : candidates) {
    int neighbours = 0;
    if (c.views_disagree)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int yy = c.y + dy, xx = c.x + dx;
          if ((dx || dy) && yy >= 0 && yy < rows && xx >= 0 && xx < cols)
            neighbours += disagree.at<std::uint8_t>(yy, xx);
        }
    if (c.views_disagree && neighbours >= need) {
      ++out.counts.rejected_non_lambertian;
      out.classification.at<std::uint8_t>(c.y, c.x) =
          static_cast<std::uint8_t>(ShadowPixelClass::kNonLambertian);
    } else {
      candidates[kept++] = c;
    }
  }
  candidates.resize(kept);
}

// The grey test, on the evidence of a neighbourhood rather than of a pixel: at
// 2-3 DN of sensor noise one pixel's chromaticity shift is as large as a
// shadow's, but a shadow is a region and the mean shift of the candidates in a
// (2r+1)^2 box around each one has the noise variance / N. A candidate is grey
// ("darkened alike", e.g. wet ground) when fewer than min_region_candidates
// candidates share its box, or when |mean s|^2 < max(grey_k^2 mean var / N,
// min_chroma_shift^2): the floor, on a mean that noise no longer moves, is the
// shift no sun's shadow lacks and no albedo change has.
void ShadowDetector::Impl::reject_grey_regions(ShadowFrameResult& out) {
  if (candidates.empty()) return;
  const int r = config.grey_region_radius_px;
  // The candidates are in row-scan order (classify_pixels); the box sums
  // cost a few column sums per candidate (point_box_sums.hpp).
  box_points.clear();
  for (const Candidate& c : candidates)
    box_points.push_back({c.x, c.y, cv::Vec4d(c.shift[0], c.shift[1], c.shift_var, 1.0)});
  const int cols = out.candidates.cols;
  shadow::point_box_sums(box_points, cols, r, small_sums, box_scratch);
  const double k2 = config.grey_k_sigma * config.grey_k_sigma;
  const double floor2 = config.min_chroma_shift * config.min_chroma_shift;
  // Not grey at radius `radius`: enough candidates, and a mean shift beyond
  // both its noise and the floor.
  // `near`: the mean shift of the candidate's own small box, which must lie
  // nearer the wide region's mean than grey (zero shift): a region that mixes
  // a shadow with a grey patch beside it has a mean shift, and the grey part
  // of the mix must not pass by it.
  const auto passes = [&](const cv::Vec4d& sum, const cv::Vec4d* near) {
    const double n = sum[3];
    if (n < config.min_region_candidates) return false;
    const double mr = sum[0] / n, mb = sum[1] / n, mean_var = sum[2] / n;
    const double m2 = mr * mr + mb * mb;
    // |a - m|^2 < |a|^2  <=>  a . m > |m|^2 / 2 (a = the small box's mean)
    if (near != nullptr && !(((*near)[0] * mr + (*near)[1] * mb) / (*near)[3] > 0.5 * m2)) return false;
    return m2 >= std::max(k2 * mean_var / n, floor2);
  };
  // The wider box is for noise only: a small box that has its candidates
  // and a mean shift beyond the floor, but not beyond its noise. One whose
  // mean lies below the floor is grey whatever the noise.
  const auto noise_limited = [&](const cv::Vec4d& sum) {
    const double n = sum[3];
    if (n < config.min_region_candidates) return false;
    const double mr = sum[0] / n, mb = sum[1] / n;
    return mr * mr + mb * mb >= floor2;
  };
  // The wide box only where the small one cannot decide (most of a
  // shadow's candidates pass in their small box).
  need_wide.resize(candidates.size());
  for (std::size_t i = 0; i < candidates.size(); ++i)
    need_wide[i] = !passes(small_sums[i], nullptr) && noise_limited(small_sums[i]) ? 1 : 0;
  shadow::point_box_sums(box_points, cols, 2 * r, wide_sums, box_scratch, &need_wide);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const Candidate& c = candidates[i];
    // A candidate at a shadow's edge or in a sparse part of it (noise
    // rejected its neighbours) has few candidates in its box, and at 2-3 DN
    // their mean is not precise enough; the box of twice the radius holds
    // about four times as many, so half the noise on their mean. The floor
    // holds at both radii, so a grey region stays grey at either; at the
    // wider one the candidate's own box must look like the region.
    const cv::Vec4d& small = small_sums[i];
    const bool grey = !passes(small, nullptr) && !(need_wide[i] != 0 && passes(wide_sums[i], &small));
    if (grey) {
      ++out.counts.rejected_grey;
      out.classification.at<std::uint8_t>(c.y, c.x) = static_cast<std::uint8_t>(ShadowPixelClass::kGrey);
    } else {
      candidates[kept++] = c;
    }
  }
  candidates.resize(kept);
}

// Candidates next to a depth change see the moving object's colour bleeding
// into theirs (anti-aliasing, stereo fattening); they become unusable.
void ShadowDetector::Impl::reject_near_moving(ShadowFrameResult& out) {
  cv::Mat near;
  const int r = config.moving_margin_px, below = config.moving_margin_below_px;
  if (r > 0)
    cv::dilate(out.moving, near, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * r + 1, 2 * r + 1)));
  else
    near = out.moving;
  if (below > 0) {
    // A column kernel anchored at its last row: a pixel is near when a moving
    // pixel lies up to `below` rows above it (the object's feet on the ground).
    const cv::Mat column = cv::Mat::ones(below + 1, 1, CV_8UC1);
    cv::Mat down;
    cv::dilate(out.moving, down, column, cv::Point(0, below));
    cv::max(near, down, near);
  }
  reject_unusable(out, [&](const Candidate& c) { return near.at<std::uint8_t>(c.y, c.x) != 0; });
}

template <typename Predicate>
void ShadowDetector::Impl::reject_unusable(ShadowFrameResult& out, Predicate unusable) {
  std::size_t kept = 0;
  for (const Candidate& c : candidates) {
    if (unusable(c)) {
      --out.counts.candidates;
      ++out.counts.rejected_unusable;
      out.candidates.at<std::uint8_t>(c.y, c.x) = 0;
      out.classification.at<std::uint8_t>(c.y, c.x) = static_cast<std::uint8_t>(ShadowPixelClass::kUnusable);
    } else {
      candidates[kept++] = c;
    }
  }
  candidates.resize(kept);
}

// A candidate whose neighbourhood is mostly depth change lies on (or at the
// outline of) the moving object: stereo noise makes a few of the object's
// pixels, those closest in depth to the surface behind (feet, legs), pass the
// per-pixel depth test, but around them nearly every pixel changed depth. Stereo
// noise on a static surface makes isolated, sparse depth changes instead.
void ShadowDetector::Impl::reject_in_dense_moving(ShadowFrameResult& out) {
  if (candidates.empty()) return;
  // Opening first: sparse stereo-noise depth changes vanish, the object stays.
  cv::morphologyEx(out.moving, moving_open, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
  cv::integral(moving_open, moving_integral, CV_32S);
  const int r = config.moving_density_radius_px;
  const int rows = out.moving.rows, cols = out.moving.cols;
  const double max_fraction = config.moving_density_max;
  reject_unusable(out, [&](const Candidate& c) {
    const int x0 = std::max(c.x - r, 0), x1 = std::min(c.x + r + 1, cols);
    const int y0 = std::max(c.y - r, 0), y1 = std::min(c.y + r + 1, rows);
    const int sum = moving_integral.at<int>(y1, x1) - moving_integral.at<int>(y0, x1) -
                    moving_integral.at<int>(y1, x0) + moving_integral.at<int>(y0, x0);
    return sum / 255.0 / ((x1 - x0) * (y1 - y0)) > max_fraction;
  });
}

// Verification: the direction vote, the sun/sky ratio vote among the
// candidates along that direction, the penumbra test and the cleaning, in that
// order; then the observations of the pixels left.
void ShadowDetector::Impl::verify(ShadowFrameResult& out, const cv::Vec3f& gain,
                                  const shadow::StoredFrame& ref, const LinearImage& image) {
  votes.clear();
  for (const Candidate& c : candidates)
    if (c.votes) votes.push_back(c.shift);
  shadow::VoteConfig vc{config.vote_bins, config.angle_tolerance_deg, config.min_votes};
  const shadow::VoteResult vote = shadow::vote_blue_shift(votes, vc, histogram);
  out.direction_found = vote.found;
  if (vote.found) out.blue_shift_direction = cv::Vec2d(vote.direction[0], vote.direction[1]);
  accept_by_ratio(out, vote);
  if (config.penumbra_fraction > 0) reject_penumbra(out);
  if (config.min_verified_neighbours > 0) reject_isolated(out);
  if (config.umbra_min_share > 0) reject_without_umbra(out);

  using C = ShadowPixelClass;
  out.observations.reserve(candidates.size());
  for (const Candidate& c : candidates) {
    out.classification.at<std::uint8_t>(c.y, c.x) = static_cast<std::uint8_t>(C::kVerified);
    const cv::Vec3f& r = ref.rgb.at<cv::Vec3f>(c.y, c.x);
    out.observations.push_back({c.x, c.y, cv::Vec3f(gain[0] * r[0], gain[1] * r[1], gain[2] * r[2]),
                                image.rgb.at<cv::Vec3f>(c.y, c.x)});
  }
  out.counts.verified = static_cast<std::int64_t>(candidates.size());
}

// Keeps the candidates that agree with the frame: along the winning direction
// when the ratio test is off; otherwise within tolerance of the ratio mode that
// the candidates along the direction voted for (whatever their own direction:
// near the mode, a shift off the direction is noise on a weak shadow). Marks
// them verified, the rest off-direction or off-ratio.
void ShadowDetector::Impl::accept_by_ratio(ShadowFrameResult& out, const shadow::VoteResult& direction) {
  const float cos_tol = static_cast<float>(std::cos(config.angle_tolerance_deg * std::numbers::pi / 180.0));
  along_direction.assign(candidates.size(), 0);
  votes.clear();
  for (std::size_t i = 0; i < candidates.size(); ++i)
    if (direction.found && shadow::consistent_with(candidates[i].shift, direction.direction, cos_tol)) {
      along_direction[i] = 1;
      if (candidates[i].ratio_tolerance > 0 && candidates[i].votes) votes.push_back(candidates[i].ratio);
    }
  const bool use_ratio = config.ratio_tolerance > 0;
  shadow::RatioVoteResult ratio;
  if (use_ratio && direction.found) {
    shadow::RatioVoteConfig rc;
    rc.min_votes = config.min_votes;
    rc.refine_half_width = std::max(config.ratio_tolerance, rc.refine_half_width);
    ratio = shadow::vote_sun_sky_ratio(votes, rc, histogram, vote_scratch, vote_integral);
    out.ratio_found = ratio.found;
    if (ratio.found) out.sun_sky_ratio = cv::Vec2d(ratio.mode[0], ratio.mode[1]);
  }
  using C = ShadowPixelClass;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const Candidate& c = candidates[i];
    bool accept = along_direction[i] != 0;
    if (use_ratio) {
      const float t = c.ratio_tolerance;  // 0: no ratio point, never accepted
      accept = ratio.found && t > 0 && std::abs(c.ratio[0] - ratio.mode[0]) <= t &&
               std::abs(c.ratio[1] - ratio.mode[1]) <= t;
    }
    if (accept) {
      out.verified.at<std::uint8_t>(c.y, c.x) = 255;
      candidates[kept++] = c;
    } else if (along_direction[i]) {
      ++out.counts.rejected_off_ratio;
      out.classification.at<std::uint8_t>(c.y, c.x) = static_cast<std::uint8_t>(C::kOffRatio);
    } else {
      ++out.counts.rejected_off_direction;  // classification is already kOffDirection
    }
  }
  candidates.resize(kept);
}

// A pixel on a shadow's edge (the sun partly hidden, or a pixel half in the
// shadow) darkens less than the full shadow beside it and, as a ratio,
// underestimates E_sun. It is dropped when it darkened by less than
// penumbra_fraction of the darkest accepted pixel near it: with 0.5, the sun
// is more than half visible there (the truth masks' own criterion).
void ShadowDetector::Impl::reject_penumbra(ShadowFrameResult& out) {
  if (candidates.empty()) return;
  // Only the candidates' bounding box (plus the radius) is mapped: shadows
  // cover a small part of most frames.
  const int r = config.penumbra_radius_px;
  const cv::Rect box = candidate_bounds(candidates, r, out.verified.size());
  darkening.create(box.size(), CV_32FC1);
  darkening.setTo(0);
  for (const Candidate& c : candidates) darkening.at<float>(c.y - box.y, c.x - box.x) = c.darkening;
  const int side = 2 * r + 1;
  cv::dilate(darkening, darkest_near, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(side, side)));
  const float fraction = static_cast<float>(config.penumbra_fraction);
  drop_verified(out, ShadowPixelClass::kPenumbra, out.counts.rejected_penumbra, [&](const Candidate& c) {
    return c.darkening < fraction * darkest_near.at<float>(c.y - box.y, c.x - box.x);
  });
}

// A verified pixel with fewer than min_verified_neighbours verified
// 8-neighbours is noise on an edge, not a shadow.
void ShadowDetector::Impl::reject_isolated(ShadowFrameResult& out) {
  if (candidates.empty()) return;
  // The mask before any is dropped, over the candidates' box only (a
  // neighbour outside it is not verified), with a border of one unverified
  // pixel: every candidate has its eight neighbours in it, so they are
  // counted without a bounds test (this runs once per verified pixel).
  const cv::Rect box = candidate_bounds(candidates, 0, out.verified.size());
  verified_before.create(box.height + 2, box.width + 2, CV_8UC1);
  verified_before.setTo(0);
  out.verified(box).copyTo(verified_before(cv::Rect(1, 1, box.width, box.height)));
  const auto step = static_cast<std::ptrdiff_t>(verified_before.step1());
  drop_verified(out, ShadowPixelClass::kIsolated, out.counts.rejected_isolated, [&](const Candidate& c) {
    const std::uint8_t* p = verified_before.ptr<std::uint8_t>(c.y - box.y + 1) + (c.x - box.x + 1);
    const int neighbours = (p[-step - 1] != 0) + (p[-step] != 0) + (p[-step + 1] != 0) + (p[-1] != 0) +
                           (p[1] != 0) + (p[step - 1] != 0) + (p[step] != 0) + (p[step + 1] != 0);
    return neighbours < config.min_verified_neighbours;
  });
}

// The umbra test (ShadowConfig::umbra_min_share): the frame's verified pixels
// must be mostly about as dark as its deepest ones.
void ShadowDetector::Impl::reject_without_umbra(ShadowFrameResult& out) {
  if (candidates.empty()) return;
  darkening_buf.clear();
  for (const Candidate& c : candidates) darkening_buf.push_back(c.darkening);
  const auto q =
      static_cast<std::ptrdiff_t>(config.umbra_quantile * static_cast<double>(darkening_buf.size() - 1));
  std::nth_element(darkening_buf.begin(), darkening_buf.begin() + q, darkening_buf.end());
  const float deep =
      static_cast<float>(config.umbra_relative_depth) * darkening_buf[static_cast<std::size_t>(q)];
  std::size_t n_deep = 0;
  for (const Candidate& c : candidates) n_deep += c.darkening >= deep ? 1 : 0;
  out.umbra_share = static_cast<double>(n_deep) / static_cast<double>(candidates.size());
  if (out.umbra_share >= config.umbra_min_share) return;
  drop_verified(out, ShadowPixelClass::kNoUmbra, out.counts.rejected_no_umbra,
                [](const Candidate&) { return true; });
}

// Verified candidates for which `drop` holds leave the list and the verified
// mask, and take class `why` (counted in `counter`).
template <typename Predicate>
void ShadowDetector::Impl::drop_verified(ShadowFrameResult& out, ShadowPixelClass why, std::int64_t& counter,
                                         Predicate drop) {
  std::size_t kept = 0;
  for (const Candidate& c : candidates) {
    if (drop(c)) {
      out.verified.at<std::uint8_t>(c.y, c.x) = 0;
      out.classification.at<std::uint8_t>(c.y, c.x) = static_cast<std::uint8_t>(why);
      ++counter;
    } else {
      candidates[kept++] = c;
    }
  }
  candidates.resize(kept);
}

}  // namespace probeless

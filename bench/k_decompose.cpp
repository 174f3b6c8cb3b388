// k_decompose: where the sun/sky ratio k's error of a recording comes from.
//
// Runs the pipeline over a recording with truth and, beside it, feeds its own
// estimators with shadow samples in which one estimated quantity at a time is
// replaced by the truth: the geometry the samples are gathered in (stereo or
// truth depth and normals), the shadow pixels (the shadow stage's or the truth
// dynamic_shadow mask), the per-sample V_sky and sky moment (gathered, or a
// dense reference march on truth depth), the gather's march steps and the
// indirect term (on / off); beside them, stereo depth with the moving object's
// silhouette spill replaced by the static depth where the colour is the static
// background's ("colour outline"). Prints, per variant, the signed error of the median
// k per channel, the mean relative bias of the samples' V_sky (shadowed and
// lit) against the reference march at the same pixels, the sun frames that
// published the non-uniform sky and the circumsolar h their reasons quote (the
// step's or the fit's, docs/estimator.md "Model selection"), and the shadowed
// ground's albedo measured from the truth alone (add_ground_albedo). For the
// plain stereo variant it also splits the gathered G by what its rays land on
// (the truth's object ids and moving object: share of G and of the
// hemisphere), and runs variants whose gather takes the truth's
// non-Lambertian object as unseen (the fill) or the moving object as unseen
// or black (its image shows the side the camera faces, not the side its
// shadow sees), and one whose gather takes the moving object's unsunlit
// side's radiance for its image's (SampleBuilderConfig::occluder_unsunlit,
// under that variant's own previous estimate).
//
//   k_decompose DIR [--preset P] [--steps 12,48] [--reference-dirs 256] [--margin REL]
//               [--noise-sigmas N] [--spill-px P] [--albedo A] [--only-stereo]
//               [--front-faces DEG] [--sky-front-faces]
//
// --margin sets the gather's noise_margin_rel, --noise-sigmas its noise_sigmas
// (the margin from the depth noise measured at the marched pixel), --spill-px
// the sample builder's moving_spill_px;
// --albedo sets every variant's albedo_prior (the albedo a fixed G level rests
// on, e.g. the truth's that the last line prints); --only-stereo keeps the variants with stereo depth and
// "truth depth" (the fast subset); --front-faces turns on the gather's
// front-face rule with that margin (gather_front_faces, back_face_margin_deg),
// --sky-front-faces its V_sky part (gather_sky_front_faces).
//
// A diagnostic: the pipeline's published figures come from `probeless eval`.
#include "pipeline/frame_measures.hpp"
#include "pipeline/gather_maps.hpp"
#include "pipeline/sample_builder.hpp"
#include "pipeline/static_depth.hpp"
#include "probeless/estimate.hpp"
#include "probeless/geometry.hpp"
#include "probeless/pipeline.hpp"
#include "probeless/pipeline_config.hpp"
#include "probeless/recording.hpp"
#include "probeless/response.hpp"
#include "probeless/stage_configs.hpp"
#include "probeless/sun.hpp"
#include "probeless/truth.hpp"

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include "probeless/image_file.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

namespace probeless {
namespace {

// StereoTruthWalker: stereo depth, but the truth's within a few pixels of the moving object.
// StereoTruthShadow: the same on the moving object's shadow.
// StereoOutline: stereo depth, the static scene's where the depth moved nearer
// but the colour is the static background's (the silhouette's spill).
enum class Geometry { Stereo, Truth, StereoTruthWalker, StereoTruthShadow, StereoOutline };
constexpr int kGeometries = 5;
enum class Pixels { Pipeline, Truth };

struct Variant {
  std::string name;
  Geometry geometry = Geometry::Stereo;
  Geometry normals = Geometry::Stereo;
  Pixels pixels = Pixels::Pipeline;
  int steps = 12;
  bool indirect = true;
  bool reference_vsky = false;  // V_sky and M of every sample from the reference march
  // 0: the gather maps as they are; else the colour of the truth's pixels of
  // one kind replaced (FrameData::maps_replaced[exclude - 1]).
  int exclude = 0;
  // The shadowed frame's gather takes the moving object's unsunlit radiance
  // (the pipeline's [pipeline.estimate] occluder_unsunlit), else its image's.
  bool occluder_unsunlit = false;
};

// The replacements a variant can gather with (the truth's pixels of a kind).
const char* const kReplacements[] = {"non-Lambertian as fill", "moving object as fill", "moving object as 0",
                                     "moving object + non-Lambertian as 0"};
constexpr int kReplacementCount = 4;

// What the tool keeps of a frame: its linear image and both geometries, full
// resolution and as the gather maps the pipeline would march.
struct FrameData {
  TimePoint t;
  LinearImage image;  // the left image, linear, with its flags
  cv::Mat linear, depth_stereo, normals_stereo, depth_truth, normals_truth;
  cv::Mat depth_walker;             // stereo depth with the truth's around the moving object
  cv::Mat depth_shadow;             // stereo depth with the truth's on the moving object's shadow
  cv::Mat depth_outline;            // stereo depth, the spill of the silhouette replaced by the static depth
  GatherMaps maps[kGeometries][2];  // [depth source][normal source]
  GatherMaps maps_replaced[kReplacementCount];  // stereo maps with kReplacements' colours
  cv::Mat glossy, wet;                          // CV_32F 0/1: the truth's non-Lambertian object, wet patches
  std::vector<cv::Mat> kinds;                   // CV_32F 0/1 per HitKind: what the left pixel shows
  double exposure_factor = 1;
};

struct VariantState {
  Variant v;
  std::unique_ptr<IlluminationEstimator> estimator;
  Illumination last;  // the estimator's previous frame (the light the moving object is under)
  std::array<std::vector<double>, 3> k_rel;  // k / k_true per sun frame
  int gradient_frames = 0;                   // sun frames that published the non-uniform sky
  std::vector<double> h;                     // the circumsolar h the frame's reason quotes
  double vs_bias_sum = 0, vl_bias_sum = 0;   // sum of V / V_ref - 1 over frames
  int vbias_frames = 0;
  // Sums over the samples of the gathered G (shadowed, lit), of its part from
  // rays that land on the non-Lambertian object / wet patches, and of the
  // cosine-weighted share of the hemisphere those rays take.
  struct Source {
    cv::Vec3d g_part{0, 0, 0};
    double solid = 0;
  };
  cv::Vec3d g_sum[2] = {{0, 0, 0}, {0, 0, 0}};
  Source glossy[2], wet[2];
  std::vector<Source> kinds[2];  // per HitKind
  long long g_samples = 0;
  // Sums of G_s / P_shadow and of the non-Lambertian part over it: times
  // albedo / pi, G's share of the shadowed light (pi P / albedo = irradiance).
  cv::Vec3d g_over_p{0, 0, 0}, glossy_over_p{0, 0, 0};
  long long samples = 0;
  // The moving object's occlusion of each sample, H = max(0, V_lit - V_shadow):
  // gathered (this variant's samples), on the reference march (truth depth,
  // the walker included) and from the shadow's light (H_light, below).
  struct Occlusion {
    std::vector<double> ratio;  // H / H_ref per sample with H_ref > kMinHidden
    double h = 0, ref = 0, light = 0, h_light = 0, hh = 0;
    double diff = 0, diff_light = 0, dd = 0;  // the same for V_lit - V_shadow of the samples
    std::vector<double> diff_ratio;
    long long n = 0;
    // Per bin of H_ref (kHiddenBins): sums of H, H_ref, H_light and the count.
    std::array<std::array<double, 4>, 5> bins{};
  } occlusion;
};

// A sample whose reference occlusion is below this hides too little sky for
// a per-sample ratio (its H is mostly the march's noise).
constexpr double kMinHidden = 0.02;
constexpr double kHiddenBins[] = {0.0, 0.02, 0.05, 0.1, 0.2, 2.0};

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

std::vector<Variant> variants(const std::vector<int>& steps) {
  std::vector<Variant> out;
  for (const int s : steps) {
    const std::string st = " " + std::to_string(s) + " steps";
    for (const bool g : {true, false}) {
      const std::string gs = g ? "" : ", G off";
      out.push_back({"stereo" + st + gs, Geometry::Stereo, Geometry::Stereo, Pixels::Pipeline, s, g, false});
      if (g)
        out.push_back({"stereo, moving object's unsunlit side" + st, Geometry::Stereo, Geometry::Stereo,
                       Pixels::Pipeline, s, g, false, 0, true});
      for (int r = 0; g && r < kReplacementCount; ++r)
        out.push_back({std::string("stereo, ") + kReplacements[r] + st, Geometry::Stereo, Geometry::Stereo,
                       Pixels::Pipeline, s, g, false, r + 1});
      out.push_back(
          {"stereo, ref V" + st + gs, Geometry::Stereo, Geometry::Stereo, Pixels::Pipeline, s, g, true});
      out.push_back({"stereo, truth at walker" + st + gs, Geometry::StereoTruthWalker, Geometry::Stereo,
                     Pixels::Pipeline, s, g, false});
      out.push_back({"stereo, truth at shadow" + st + gs, Geometry::StereoTruthShadow, Geometry::Stereo,
                     Pixels::Pipeline, s, g, false});
      out.push_back({"stereo, colour outline" + st + gs, Geometry::StereoOutline, Geometry::Stereo,
                     Pixels::Pipeline, s, g, false});
      out.push_back(
          {"truth depth" + st + gs, Geometry::Truth, Geometry::Stereo, Pixels::Pipeline, s, g, false});
      out.push_back(
          {"truth depth+n" + st + gs, Geometry::Truth, Geometry::Truth, Pixels::Pipeline, s, g, false});
      out.push_back(
          {"truth depth+n+mask" + st + gs, Geometry::Truth, Geometry::Truth, Pixels::Truth, s, g, false});
      out.push_back(
          {"truth all, ref V" + st + gs, Geometry::Truth, Geometry::Truth, Pixels::Truth, s, g, true});
    }
  }
  return out;
}

// The truth's shadow observations of frame i against frame i - lag, the lit
// pixel brought to frame i's exposure (as the shadow stage's gain does).
ShadowFrameResult truth_observations(const Truth& truth, const FrameData& now, const FrameData& lit,
                                     std::size_t i, int lag) {
  ShadowFrameResult r;
  r.compared = true;
  r.index = static_cast<std::int64_t>(i);
  r.reference_index = static_cast<std::int64_t>(i) - lag;
  const cv::Mat mask = truth_mask(truth, "dynamic_shadow", i);
  const cv::Mat occl = truth_mask(truth, "occluder", i - static_cast<std::size_t>(lag));
  const float gain = static_cast<float>(now.exposure_factor / lit.exposure_factor);
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) {
      if (!mask.at<std::uint8_t>(y, x) || (!occl.empty() && occl.at<std::uint8_t>(y, x))) continue;
      ShadowObservation o;
      o.x = x, o.y = y;
      o.lit = lit.linear.at<cv::Vec3f>(y, x) * gain;
      o.shadow = now.linear.at<cv::Vec3f>(y, x);
      r.observations.push_back(o);
    }
  return r;
}

// The reference march's V_sky and M at a pixel, shadowed and lit frame.
struct Reference {
  HemisphereSample shadowed, lit;
};
using ReferenceCache = std::map<std::pair<int, int>, Reference>;

// V_sky and M of the samples from a dense march on truth depth and normals
// (computed once per pixel and frame, shared by the variants).
void reference_vsky(std::vector<ShadowSample>& samples, const FrameData& now, const FrameData& lit,
                    const Rig& rig, const VskyConfig& ref, ReferenceCache& cache, bool replace,
                    double& vs_bias, double& vl_bias) {
  std::vector<cv::Point> px;
  for (const auto& s : samples)
    if (!cache.count({s.x, s.y})) px.emplace_back(s.x, s.y);
  const auto hs =
      gather_hemisphere(px, now.depth_truth, now.normals_truth, now.linear, rig.camera, rig.pose, ref);
  const auto hl =
      gather_hemisphere(px, lit.depth_truth, lit.normals_truth, lit.linear, rig.camera, rig.pose, ref);
  for (std::size_t j = 0; j < px.size(); ++j) cache[{px[j].x, px[j].y}] = {hs[j], hl[j]};
  double ss = 0, sr = 0, ls = 0, lr = 0;
  for (auto& s : samples) {
    const Reference& r = cache.at({s.x, s.y});
    if (!std::isfinite(r.shadowed.vsky) || !std::isfinite(r.lit.vsky)) continue;
    ss += s.vsky_shadowed, sr += r.shadowed.vsky;
    ls += s.vsky_lit, lr += r.lit.vsky;
    if (!replace) continue;
    s.vsky_shadowed = r.shadowed.vsky, s.vsky_lit = r.lit.vsky;
    s.hidden_sky = NAN;  // the reference's V_lit - V_shadow
    s.sky_moment_shadowed = r.shadowed.sky_moment, s.sky_moment_lit = r.lit.sky_moment;
  }
  vs_bias = sr > 0 ? ss / sr - 1 : NAN;
  vl_bias = lr > 0 ? ls / lr - 1 : NAN;
}

// The sky the moving object hides from each sample: H = max(0, V_l - V_s)
// gathered, on the reference march, and as the shadow's light says it. With
// r = P_shadow / P_sun (green), the truth's k = U/S and the truth's n.s, a
// sample lit by sun and sky and shadowed from the sun has
// r = V_s / (k n.s + V_l) without interreflection, so the shadow's light says
// V_s = r (k n.s + V_l_ref) and H_light = V_l_ref - V_s (any light the
// shadowed pixel gets from surfaces, the walker's own included, makes
// H_light smaller; a sky brighter where the walker hides it, larger).
void add_occlusion(VariantState::Occlusion& out, const std::vector<ShadowSample>& samples,
                   const ReferenceCache& cache, const FrameData& now, const cv::Vec3d& sun, double k_true) {
  for (const auto& s : samples) {
    const auto it = cache.find({s.x, s.y});
    if (it == cache.end()) continue;
    const Reference& r = it->second;
    const double ns = cv::Vec3d(now.normals_truth.at<cv::Vec3f>(s.y, s.x)).dot(sun);
    const double ratio = s.shadow[1] / s.lit[1];
    if (!std::isfinite(r.shadowed.vsky) || !std::isfinite(r.lit.vsky) || !(ns > 0.1) ||
        !std::isfinite(ratio) || !std::isfinite(s.vsky_lit) || !std::isfinite(s.vsky_shadowed))
      continue;
    const double h = std::isfinite(s.hidden_sky)
                         ? static_cast<double>(s.hidden_sky)
                         : std::max(0.0, static_cast<double>(s.vsky_lit - s.vsky_shadowed));
    const double h_ref = std::max(0.0, static_cast<double>(r.lit.vsky - r.shadowed.vsky));
    const double h_light = r.lit.vsky - ratio * (k_true * ns + r.lit.vsky);
    const double diff = std::max(0.0, static_cast<double>(s.vsky_lit - s.vsky_shadowed));
    out.h += h, out.ref += h_ref, out.light += h_light;
    out.h_light += h * h_light, out.hh += h * h;
    out.diff += diff, out.diff_light += diff * h_light, out.dd += diff * diff;
    ++out.n;
    if (h_ref > kMinHidden) out.ratio.push_back(h / h_ref), out.diff_ratio.push_back(diff / h_ref);
    for (std::size_t b = 0; b < out.bins.size(); ++b)
      if (h_ref >= kHiddenBins[b] && h_ref < kHiddenBins[b + 1]) {
        out.bins[b][0] += h, out.bins[b][1] += h_ref, out.bins[b][2] += h_light, out.bins[b][3] += 1;
        break;
      }
  }
}

struct Args {
  std::string dir, preset = "balanced";
  std::vector<int> steps{12, 48};
  int reference_dirs = 256;
  float margin = -1;        // the gather's noise_margin_rel, when >= 0
  float noise_sigmas = -1;  // the gather's noise_sigmas, when >= 0
  float spill_px = -1;      // the sample builder's moving_spill_px, when >= 0
  bool only_stereo = false;
  double albedo = NAN;          // every variant's albedo_prior, when given
  double front_faces_deg = -1;  // the gather's back-face margin, when >= 0 (the rule on)
  bool sky_front_faces = false;
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    if (s == "--preset" && i + 1 < argc)
      a.preset = argv[++i];
    else if (s == "--steps" && i + 1 < argc) {
      a.steps.clear();
      std::stringstream ss(argv[++i]);
      for (std::string t; std::getline(ss, t, ',');) a.steps.push_back(std::stoi(t));
    } else if (s == "--margin" && i + 1 < argc)
      a.margin = std::stof(argv[++i]);
    else if (s == "--noise-sigmas" && i + 1 < argc)
      a.noise_sigmas = std::stof(argv[++i]);
    else if (s == "--spill-px" && i + 1 < argc)
      a.spill_px = std::stof(argv[++i]);
    else if (s == "--albedo" && i + 1 < argc)
      a.albedo = std::stod(argv[++i]);
    else if (s == "--only-stereo")
      a.only_stereo = true;
    else if (s == "--front-faces" && i + 1 < argc)
      a.front_faces_deg = std::stod(argv[++i]);
    else if (s == "--sky-front-faces")
      a.sky_front_faces = true;
    else if (s == "--reference-dirs" && i + 1 < argc)
      a.reference_dirs = std::stoi(argv[++i]);
    else
      a.dir = s;
  }
  if (a.dir.empty()) {
    std::fprintf(stderr,
                 "usage: k_decompose DIR [--preset P] [--steps 12,48] [--reference-dirs N] [--margin REL] "
                 "[--noise-sigmas N] [--spill-px P] [--albedo A] [--only-stereo] [--front-faces DEG] "
                 "[--sky-front-faces]\n");
    std::exit(2);
  }
  return a;
}

// The albedo of the shadowed ground from the truth alone: on the pixels of
// the truth's new shadow (dynamic_shadow of frame i, not the moving object two
// frames earlier), up-facing (truth normal z > 0.9) and facing the sun
// (n.s > 0.1), P_lit - P_shadow = (albedo / pi) E_sun_perp (n.s) when the
// sky and the interreflection the pixel sees are the same in both frames, so
// albedo = pi (P_lit - P_shadow) / (E_sun_perp n.s), P in the renderer's units
// (linear / K / the frame's exposure factor). The albedo a fixed G level
// should rest on (docs/estimator.md, "Winter-low-sun's red k").
void add_ground_albedo(const Truth& truth, const FrameData& now, const FrameData& lit, std::size_t i,
                       std::array<std::vector<double>, 3>& out) {
  const std::size_t lag = static_cast<std::size_t>(truth.diff_lag_frames);
  const cv::Mat shadow = truth_mask(truth, "dynamic_shadow", i);
  const cv::Mat walker = truth_mask(truth, "occluder", i - lag);
  if (shadow.empty() || now.normals_truth.empty()) return;
  const cv::Vec3d s = truth.sun_direction_enu;
  const Rgb e_sun = truth.light(i).E_sun_perp;
  const double scale_now = truth.exposure_K * truth.exposure(i),
               scale_lit = truth.exposure_K * truth.exposure(i - lag);
  for (int y = 0; y < shadow.rows; ++y)
    for (int x = 0; x < shadow.cols; ++x) {
      if (!shadow.at<std::uint8_t>(y, x) || (!walker.empty() && walker.at<std::uint8_t>(y, x))) continue;
      const cv::Vec3f n = now.normals_truth.at<cv::Vec3f>(y, x);
      const double ns = n.dot(cv::Vec3f(s));
      if (!(n[2] > 0.9f) || !(ns > 0.1)) continue;
      const cv::Vec3f pl = lit.linear.at<cv::Vec3f>(y, x), ps = now.linear.at<cv::Vec3f>(y, x);
      for (int c = 0; c < 3; ++c) {
        const double a = std::numbers::pi * (pl[c] / scale_lit - ps[c] / scale_now) / (e_sun[c] * ns);
        if (std::isfinite(a)) out[static_cast<std::size_t>(c)].push_back(a);
      }
    }
}

// The static scene as the stereo camera sees it: its depth (the pipeline's
// model) and, per pixel, the mean and variance of the log colour over the
// frames whose depth was the static one (the background's own colour and its
// noise).
struct StaticBackground {
  StaticDepthModel depth;
  cv::Mat log_mean, log_var;  // CV_32FC3
};

// Stereo depth with the silhouette's spill taken out: a pixel whose depth moved
// nearer than the static scene's (beyond the model's tolerance) is the moving
// object only where its colour changed too; where the colour is the static
// background's within 3 sigma in every channel, the nearer depth is a match
// that spilled over from the object beside it, and the static depth stands.
cv::Mat outline_depth(const cv::Mat& stereo, const cv::Mat& linear, TimePoint t, StaticBackground& bg) {
  const float tol = StaticDepthConfig{}.tolerance_rel, rate = StaticDepthConfig{}.follow_rate;
  const cv::Mat stat = bg.depth.update(stereo, t).clone();
  cv::Mat logc;
  cv::log(cv::max(linear, 1e-6f), logc);
  if (bg.log_mean.empty()) {
    bg.log_mean = logc.clone();
    bg.log_var = cv::Mat(linear.size(), CV_32FC3, cv::Scalar::all(0));
  }
  cv::Mat out = stereo.clone();
  for (int y = 0; y < stereo.rows; ++y)
    for (int x = 0; x < stereo.cols; ++x) {
      const float D = stereo.at<float>(y, x), S = stat.at<float>(y, x);
      if (!std::isfinite(D) || !std::isfinite(S)) continue;
      const cv::Vec3f c = logc.at<cv::Vec3f>(y, x);
      cv::Vec3f& m = bg.log_mean.at<cv::Vec3f>(y, x);
      cv::Vec3f& v = bg.log_var.at<cv::Vec3f>(y, x);
      if (std::abs(D - S) <= tol * S) {
        for (int k = 0; k < 3; ++k) {
          const float e = c[k] - m[k];
          m[k] += rate * e;
          v[k] = (1 - rate) * (v[k] + rate * e * e);
        }
        continue;
      }
      if (D >= S) continue;
      bool unchanged = true;
      for (int k = 0; k < 3; ++k) unchanged = unchanged && std::abs(c[k] - m[k]) <= 3 * std::sqrt(v[k]);
      if (unchanged) out.at<float>(y, x) = S;
    }
  return out;
}

// What a gathered ray can land on, from truth/object_id.png and the
// frame's occluder mask (the moving object counts before the static ids).
const char* const kHitKinds[] = {"ground", "walls", "other static", "non-Lambertian", "moving object"};
constexpr int kHitKindCount = 5;

// truth/object_id.png, or an empty image when the recording has none.
cv::Mat object_ids(const Truth& truth) {
  const std::filesystem::path p = truth.dir / "truth" / "object_id.png";
  return std::filesystem::exists(p) ? probeless::read_png(p) : cv::Mat();
}

std::vector<cv::Mat> hit_kinds(const Truth& truth, std::size_t i, const cv::Mat& glossy) {
  const cv::Mat ids = object_ids(truth);
  const cv::Mat walker = truth_mask(truth, "occluder", i);
  if (ids.empty() || ids.type() != CV_8UC1 || walker.empty()) return {};
  std::vector<cv::Mat> out(kHitKindCount);
  for (auto& m : out) m = cv::Mat(ids.size(), CV_32F, cv::Scalar(0));
  for (int y = 0; y < ids.rows; ++y)
    for (int x = 0; x < ids.cols; ++x) {
      const int id = ids.at<std::uint8_t>(y, x);
      int k = -1;
      if (walker.at<std::uint8_t>(y, x))
        k = 4;
      else if (!glossy.empty() && glossy.at<float>(y, x) > 0)
        k = 3;
      else if (id == 1 || id >= 200)
        k = 0;
      else if (id == 2 || id == 3)
        k = 1;
      else if (id > 0)
        k = 2;
      if (k >= 0) out[static_cast<std::size_t>(k)].at<float>(y, x) = 1;
    }
  return out;
}

// 1 where truth/object_id.png shows one of truth.json's
// scene.non_lambertian_object_ids (CV_32F; empty when there are none).
cv::Mat non_lambertian_mask(const Truth& truth) {
  std::ifstream in(truth.dir / "truth.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const auto scene = j.find("scene");
  if (scene == j.end() || !scene->contains("non_lambertian_object_ids")) return {};
  const cv::Mat ids = object_ids(truth);
  if (ids.empty() || ids.type() != CV_8UC1) return {};
  cv::Mat out(ids.size(), CV_32F, cv::Scalar(0));
  for (const auto& id : (*scene)["non_lambertian_object_ids"]) out.setTo(1.0f, ids == id.get<int>());
  return out;
}

// The gather maps with the colour `value` where any full-resolution pixel of
// a map pixel is in `mask` (NaN: the gather takes the fill colour there).
GatherMaps with_colour(const GatherMaps& maps, const cv::Mat& mask, float value) {
  GatherMaps out = maps;
  if (mask.empty()) return out;
  out.linear_rgb = maps.linear_rgb.clone();
  cv::Mat m;
  cv::resize(mask, m, maps.linear_rgb.size(), 0, 0, cv::INTER_AREA);
  out.linear_rgb.setTo(cv::Scalar::all(value), m > 0);
  return out;
}

FrameData frame_data(const Frame& f, const Pipeline& pipeline, const Truth& truth, const Rig& rig,
                     const PipelineConfig& cfg, std::size_t i, StaticBackground& bg, const cv::Mat& glossy) {
  FrameData d;
  d.glossy = glossy;
  d.kinds = hit_kinds(truth, i, glossy);
  const cv::Mat wet = truth_mask(truth, "wet", i);
  if (!wet.empty()) wet.convertTo(d.wet, CV_32F, 1.0 / 255);
  d.t = f.t;
  d.image = linearise(f.left, rig.camera.response, response_config(cfg));
  d.linear = d.image.rgb;
  d.depth_stereo = pipeline.last_geometry().depth.clone();
  d.normals_stereo = pipeline.last_geometry().normals_world.clone();
  d.depth_truth = truth_depth_m(truth, i);
  d.normals_truth = truth_normals(truth, i);
  d.exposure_factor = truth.exposure(i);
  d.depth_walker = d.depth_stereo.clone();
  const cv::Mat occl = truth_mask(truth, "occluder", i);
  if (!occl.empty()) {
    cv::Mat near;
    cv::dilate(occl, near, cv::Mat(), cv::Point(-1, -1), 24);
    d.depth_truth.copyTo(d.depth_walker, near);
  }
  d.depth_shadow = d.depth_stereo.clone();
  const cv::Mat dyn = truth_mask(truth, "dynamic_shadow", i);
  if (!dyn.empty()) {
    cv::Mat near;
    cv::dilate(dyn, near, cv::Mat(), cv::Point(-1, -1), 4);
    d.depth_truth.copyTo(d.depth_shadow, near);
  }
  d.depth_outline = outline_depth(d.depth_stereo, d.linear, f.t, bg);
  const cv::Mat* depth[kGeometries] = {&d.depth_stereo, &d.depth_truth, &d.depth_walker, &d.depth_shadow,
                                       &d.depth_outline};
  const cv::Mat* normals[2] = {&d.normals_stereo, &d.normals_truth};
  for (int a = 0; a < kGeometries; ++a)
    for (int b = 0; b < 2; ++b)
      d.maps[a][b] = make_gather_maps(static_cast<std::int64_t>(i), f.t, cfg.gather_scale, rig.camera,
                                      rig.pose, *depth[a], *normals[b], d.linear);
  const cv::Mat none;
  const cv::Mat& walker = d.kinds.empty() ? none : d.kinds[4];
  cv::Mat both = walker.empty() ? glossy : (glossy.empty() ? walker : cv::max(walker, glossy));
  d.maps_replaced[0] = with_colour(d.maps[0][0], glossy, NAN);
  d.maps_replaced[1] = with_colour(d.maps[0][0], walker, NAN);
  d.maps_replaced[2] = with_colour(d.maps[0][0], walker, 0);
  d.maps_replaced[3] = with_colour(d.maps[0][0], both, 0);
  return d;
}

// The part of each sample's gathered G that comes from rays landing on the
// pixels of `mask` (CV_32F 0..1, full resolution), and the cosine-weighted
// share of the hemisphere they take: the gather of the colour times the mask
// and of the mask itself, with a zero fill (unseen directions bring nothing).
void add_source(VariantState::Source& out, const std::vector<cv::Point>& px, const GatherMaps& maps,
                const cv::Mat& mask, const VskyConfig& gather) {
  if (mask.empty() || px.empty()) return;
  cv::Mat m, m3, part;
  cv::resize(mask, m, maps.linear_rgb.size(), 0, 0, cv::INTER_AREA);
  cv::merge(std::vector<cv::Mat>{m, m, m}, m3);
  part = maps.linear_rgb.mul(m3);
  const cv::Vec3f zero(0, 0, 0);
  const auto g =
      gather_hemisphere(px, maps.depth, maps.normals_world, part, maps.camera, maps.pose, gather, zero);
  const auto w =
      gather_hemisphere(px, maps.depth, maps.normals_world, m3, maps.camera, maps.pose, gather, zero);
  for (std::size_t j = 0; j < px.size(); ++j) {
    if (!std::isfinite(g[j].indirect[0]) || !std::isfinite(w[j].indirect[0])) continue;
    out.g_part += cv::Vec3d(g[j].indirect);
    out.solid += w[j].indirect[0] / std::numbers::pi;
  }
}

// Where the samples' gathered G comes from (the plain stereo variant only).
void add_g_sources(VariantState& vs, const std::vector<ShadowSample>& samples, const FrameData& now,
                   const FrameData& lit, const VskyConfig& gather) {
  std::vector<cv::Point> px[2];
  for (const auto& s : samples) {
    if (!std::isfinite(s.indirect_shadowed[0]) || !std::isfinite(s.indirect_lit[0])) continue;
    px[0].push_back(now.maps[0][0].to_map(s.x, s.y));
    px[1].push_back(lit.maps[0][0].to_map(s.x, s.y));
    vs.g_sum[0] += cv::Vec3d(s.indirect_shadowed);
    vs.g_sum[1] += cv::Vec3d(s.indirect_lit);
    ++vs.g_samples;
    for (int c = 0; c < 3; ++c) vs.g_over_p[c] += s.indirect_shadowed[c] / std::max(1e-6f, s.shadow[c]);
  }
  const FrameData* f[2] = {&now, &lit};
  for (int k = 0; k < 2; ++k) {
    add_source(vs.wet[k], px[k], f[k]->maps[0][0], f[k]->wet, gather);
    vs.kinds[k].resize(f[k]->kinds.size());
    for (std::size_t h = 0; h < f[k]->kinds.size(); ++h)
      add_source(vs.kinds[k][h], px[k], f[k]->maps[0][0], f[k]->kinds[h], gather);
    if (k == 1 || f[k]->glossy.empty() || px[k].empty()) {
      add_source(vs.glossy[k], px[k], f[k]->maps[0][0], f[k]->glossy, gather);
      continue;
    }
    // The shadowed frame's part per sample, for its share of the shadowed light.
    VariantState::Source before = vs.glossy[0];
    cv::Mat m, m3;
    cv::resize(f[k]->glossy, m, f[k]->maps[0][0].linear_rgb.size(), 0, 0, cv::INTER_AREA);
    cv::merge(std::vector<cv::Mat>{m, m, m}, m3);
    const GatherMaps& mp = f[k]->maps[0][0];
    const auto g = gather_hemisphere(px[k], mp.depth, mp.normals_world, mp.linear_rgb.mul(m3), mp.camera,
                                     mp.pose, gather, cv::Vec3f(0, 0, 0));
    std::size_t j = 0;
    for (const auto& s : samples) {
      if (!std::isfinite(s.indirect_shadowed[0]) || !std::isfinite(s.indirect_lit[0])) continue;
      for (int c = 0; c < 3; ++c)
        if (std::isfinite(g[j].indirect[c]))
          vs.glossy_over_p[c] += g[j].indirect[c] / std::max(1e-6f, s.shadow[c]);
      ++j;
    }
    add_source(before, px[k], mp, f[k]->glossy, gather);
    vs.glossy[0] = before;
  }
}

void step_variant(VariantState& vs, const Args& args, const PipelineConfig& cfg, const Rig& rig,
                  const Truth& truth, const std::map<std::size_t, FrameData>& frames, std::size_t i,
                  const ShadowFrameResult& pipeline_shadows, const ShadowEvidence& evidence,
                  ReferenceCache (&caches)[2]) {
  const Variant& v = vs.v;
  const int lag = truth.diff_lag_frames;
  const FrameData& now = frames.at(i);
  ShadowFrameResult truth_shadows;
  const ShadowFrameResult* shadows = &pipeline_shadows;
  std::size_t lit_index =
      pipeline_shadows.compared ? static_cast<std::size_t>(pipeline_shadows.reference_index) : i;
  if (v.pixels == Pixels::Truth) {
    if (i < static_cast<std::size_t>(lag)) return;
    lit_index = i - static_cast<std::size_t>(lag);
    truth_shadows = truth_observations(truth, now, frames.at(lit_index), i, lag);
    shadows = &truth_shadows;
  }
  std::vector<ShadowSample> samples;
  const SolarPosition sun = solar_position(rig.site, now.t, solar_options(cfg));
  const OccluderLight occluder = occluder_light_of(vs.last, sun.direction_enu);
  const int g = static_cast<int>(v.geometry), n = v.normals == Geometry::Truth;
  const cv::Mat& normals = n ? now.normals_truth : now.normals_stereo;
  if (shadows->compared && frames.count(lit_index)) {
    SampleBuilderConfig sc{cfg.max_votes, v.indirect, gather_config(cfg)};
    sc.gather.steps = v.steps;
    if (args.margin >= 0) sc.gather.noise_margin_rel = args.margin;
    if (args.noise_sigmas >= 0) sc.gather.noise_sigmas = args.noise_sigmas;
    if (args.spill_px >= 0) sc.moving_spill_px = args.spill_px;
    sc.occluder_unsunlit = v.occluder_unsunlit;
    if (v.exclude > 0)
      samples = build_samples(*shadows, normals, now.maps_replaced[v.exclude - 1],
                              &frames.at(lit_index).maps_replaced[v.exclude - 1], sc, occluder);
    else
      samples =
          build_samples(*shadows, normals, now.maps[g][n], &frames.at(lit_index).maps[g][n], sc, occluder);
    if (v.geometry == Geometry::Stereo && !n && v.indirect && !v.reference_vsky && !v.exclude &&
        v.pixels == Pixels::Pipeline)
      add_g_sources(vs, samples, now, frames.at(lit_index), sc.gather);
    VskyConfig ref = vsky_config(cfg);
    ref.directions = args.reference_dirs;
    ref.steps = 96;
    double bs = NAN, bl = NAN;
    if (!samples.empty()) {
      reference_vsky(samples, now, frames.at(lit_index), rig, ref, caches[v.pixels == Pixels::Truth],
                     v.reference_vsky, bs, bl);
      if (std::isfinite(bs) && std::isfinite(bl))
        vs.vs_bias_sum += bs, vs.vl_bias_sum += bl, ++vs.vbias_frames;
      if (i >= static_cast<std::size_t>(lag))
        add_occlusion(vs.occlusion, samples, caches[v.pixels == Pixels::Truth], now, truth.sun_direction_enu,
                      truth.light(i).ratio_sun_over_sky[1]);
    }
  }
  vs.samples += static_cast<long long>(samples.size());
  SunInput in;
  in.direction_enu = sun.direction_enu;
  in.above_horizon = sun.above_horizon;
  in.azimuth_deg = sun.azimuth_deg;
  in.elevation_deg = sun.elevation_deg;
  in.R_world_from_camera = rig.pose.R_world_from_camera;
  ExposureInput exposure = exposure_of(now.image);
  exposure.ground_mean = ground_mean_of(now.image, now.normals_stereo);
  const Illumination ill =
      vs.estimator->update(now.t, static_cast<std::int64_t>(i), samples, in, exposure, evidence);
  vs.last = ill;
  if (!ill.sun_present || i < static_cast<std::size_t>(lag)) return;
  const TruthFrameLight light = truth.light(i);
  for (int c = 0; c < 3; ++c) vs.k_rel[c].push_back(ill.ratio_sun_over_sky[c] / light.ratio_sun_over_sky[c]);
  vs.gradient_frames += ill.model == LightModel::SunGradientSky ? 1 : 0;
  // The step's or the fit's h, as "Model selection" quotes it in the reason.
  const std::string key = "circumsolar h = ";
  if (const auto at = ill.reason.find(key); at != std::string::npos)
    vs.h.push_back(std::strtod(ill.reason.c_str() + at + key.size(), nullptr));
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<std::size_t>(k)];
}

void print_occlusion(const std::vector<VariantState>& states) {
  std::printf(
      "  the moving object's occlusion H (the sample's hidden_sky, else V_lit - V_shadow; green): gathered / "
      "reference march (V_lit - V_shadow on truth depth) per sample (median [p10, p90], samples with H_ref > "
      "%.2f), means of H, H_ref and H_light (the shadow's light), and 1 + h = the slope of H_light on H; "
      "then the same for the samples' V_lit - V_shadow\n",
      kMinHidden);
  for (const auto& s : states) {
    const auto& o = s.occlusion;
    if (!o.n) continue;
    std::printf("  %-36s H/H_ref %.2f [%.2f, %.2f] (%zu)   mean H %.2f H_ref %.2f H_light %.2f   1+h %.2f\n",
                s.v.name.c_str(), median(o.ratio), quantile(o.ratio, 0.1), quantile(o.ratio, 0.9),
                o.ratio.size(), o.h / o.n, o.ref / o.n, o.light / o.n, o.hh > 0 ? o.h_light / o.hh : NAN);
    std::printf("    V_lit - V_shadow: /H_ref %.2f [%.2f, %.2f]   mean %.2f   1+h %.2f\n",
                median(o.diff_ratio), quantile(o.diff_ratio, 0.1), quantile(o.diff_ratio, 0.9), o.diff / o.n,
                o.dd > 0 ? o.diff_light / o.dd : NAN);
    std::printf("    by H_ref (mean H / H_ref / H_light, samples):");
    for (std::size_t b = 0; b < o.bins.size(); ++b) {
      const auto& q = o.bins[b];
      if (q[3] > 0)
        std::printf("  [%.2f, %.2f) %.3f/%.3f/%.3f %.0f", kHiddenBins[b], kHiddenBins[b + 1], q[0] / q[3],
                    q[1] / q[3], q[2] / q[3], q[3]);
    }
    std::printf("\n");
  }
}

int run(int argc, char** argv) {
  const Args args = parse(argc, argv);
  RecordingReader reader(args.dir);
  const Truth truth = read_truth(args.dir);
  const Rig& rig = reader.rig();
  PipelineConfig cfg = preset_config(args.preset);
  if (args.front_faces_deg >= 0) {
    cfg.gather_front_faces = true;
    cfg.back_face_margin_deg = args.front_faces_deg;
  }
  cfg.gather_sky_front_faces = args.sky_front_faces;
  Pipeline pipeline(rig, cfg);
  std::vector<VariantState> states;
  for (const Variant& v : variants(args.steps)) {
    if (args.only_stereo && v.name.find("stereo") != 0 && v.name.find("truth depth ") != 0) continue;
    VariantState s;
    s.v = v;
    EstimatorConfig ec = estimator_config(cfg);
    ec.use_indirect = v.indirect;
    if (std::isfinite(args.albedo)) ec.albedo_prior = args.albedo;
    s.estimator = std::make_unique<IlluminationEstimator>(ec);
    states.push_back(std::move(s));
  }
  std::map<std::size_t, FrameData> frames;
  std::array<std::vector<double>, 3> albedo;  // the shadowed ground's, from the truth
  StaticBackground background;
  const cv::Mat glossy = non_lambertian_mask(truth);
  for (std::size_t i = 0; i < reader.size(); ++i) {
    const Frame f = reader.load(i);
    pipeline.process(f);
    frames[i] = frame_data(f, pipeline, truth, rig, cfg, i, background, glossy);
    while (!frames.empty() && frames.begin()->first + 8 < i) frames.erase(frames.begin());
    const ShadowFrameResult& sh = pipeline.last_shadows();
    ShadowEvidence ev;
    ev.compared = sh.compared;
    ev.moving_object = sh.compared && sh.counts.moving > 0;
    ReferenceCache caches[2];
    for (auto& s : states) step_variant(s, args, cfg, rig, truth, frames, i, sh, ev, caches);
    const std::size_t lag = static_cast<std::size_t>(truth.diff_lag_frames);
    if (i >= lag && frames.count(i - lag)) add_ground_albedo(truth, frames[i], frames[i - lag], i, albedo);
    std::fprintf(stderr, "frame %zu done\n", i);
  }
  std::printf(
      "%s (%s): signed error of the median k (R/G/B %%), samples' V_sky bias vs reference (shadow/lit %%)\n",
      args.dir.c_str(), args.preset.c_str());
  for (const auto& s : states) {
    std::printf(
        "  %-36s k %+6.1f %+6.1f %+6.1f   V %+5.1f / %+5.1f   (%lld samples)   non-uniform sky %d of %zu, h "
        "median %.2f [%.2f, %.2f]\n",
        s.v.name.c_str(), 100 * (median(s.k_rel[0]) - 1), 100 * (median(s.k_rel[1]) - 1),
        100 * (median(s.k_rel[2]) - 1), s.vbias_frames ? 100 * s.vs_bias_sum / s.vbias_frames : NAN,
        s.vbias_frames ? 100 * s.vl_bias_sum / s.vbias_frames : NAN, s.samples, s.gradient_frames,
        s.k_rel[0].size(), median(s.h), quantile(s.h, 0.0), quantile(s.h, 1.0));
  }
  print_occlusion(states);
  for (const auto& s : states) {
    if (!s.g_samples) continue;
    std::printf(
        "  where %s's gathered G comes from (%lld samples; share of G R/G/B %%, of the hemisphere %%):\n",
        s.v.name.c_str(), s.g_samples);
    const char* frame[2] = {"shadowed", "lit"};
    for (int k = 0; k < 2; ++k) {
      const cv::Vec3d& t = s.g_sum[k];
      const auto& a = s.glossy[k];
      const auto& b = s.wet[k];
      std::printf("    %-8s non-Lambertian %5.1f %5.1f %5.1f (%4.1f)   wet %5.1f %5.1f %5.1f (%4.1f)\n",
                  frame[k], 100 * a.g_part[0] / t[0], 100 * a.g_part[1] / t[1], 100 * a.g_part[2] / t[2],
                  100 * a.solid / s.g_samples, 100 * b.g_part[0] / t[0], 100 * b.g_part[1] / t[1],
                  100 * b.g_part[2] / t[2], 100 * b.solid / s.g_samples);
    }
    for (int k = 0; k < 2; ++k)
      for (std::size_t h = 0; h < s.kinds[k].size(); ++h) {
        const auto& q = s.kinds[k][h];
        const cv::Vec3d& t = s.g_sum[k];
        std::printf("    %-8s on %-15s %5.1f %5.1f %5.1f (%4.1f)\n", frame[k], kHitKinds[h],
                    100 * q.g_part[0] / t[0], 100 * q.g_part[1] / t[1], 100 * q.g_part[2] / t[2],
                    100 * q.solid / s.g_samples);
      }
    const double a[3] = {median(albedo[0]), median(albedo[1]), median(albedo[2])};
    const double n = static_cast<double>(s.g_samples) * std::numbers::pi;
    std::printf(
        "    G_s's share of the shadowed light at the truth's albedo (R/G/B %%): %.1f %.1f %.1f, of which "
        "non-Lambertian %.1f %.1f %.1f\n",
        100 * a[0] * s.g_over_p[0] / n, 100 * a[1] * s.g_over_p[1] / n, 100 * a[2] * s.g_over_p[2] / n,
        100 * a[0] * s.glossy_over_p[0] / n, 100 * a[1] * s.glossy_over_p[1] / n,
        100 * a[2] * s.glossy_over_p[2] / n);
  }
  std::printf("  shadowed ground's albedo from the truth (R/G/B, median of %zu pixels): %.3f %.3f %.3f\n",
              albedo[0].size(), median(albedo[0]), median(albedo[1]), median(albedo[2]));
  return 0;
}

}  // namespace
}  // namespace probeless

int main(int argc, char** argv) {
  try {
    return probeless::run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "k_decompose: %s\n", e.what());
    return 1;
  }
}

#include "probeless/shadow.hpp"
#include "synthetic_scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <utility>
#include <vector>

namespace probeless {
namespace {

using test::SyntheticScene;

// Runs frames 0..count-1 through a detector; returns the results.
std::vector<ShadowFrameResult> run(const SyntheticScene& scene, int count, ShadowDetector& detector,
                                   unsigned seed = 1) {
  std::vector<ShadowFrameResult> out;
  for (int i = 0; i < count; ++i) {
    auto f = scene.render(i, seed);
    out.push_back(detector.process(scene.t(i), i, f.image, f.disparity));
  }
  return out;
}

ShadowMaskScores score(const SyntheticScene& scene, const std::vector<ShadowFrameResult>& results) {
  ShadowMaskAccumulator acc;
  for (const auto& r : results)
    if (r.compared) acc.add(r.verified, scene.dynamic_truth(static_cast<int>(r.index), 2));
  return acc.scores();
}

void expect_counts_consistent(const ShadowCounts& c) {
  EXPECT_EQ(c.candidates, c.verified + c.rejected_grey + c.rejected_off_direction + c.rejected_off_ratio +
                              c.rejected_brightened + c.rejected_penumbra + c.rejected_isolated +
                              c.rejected_no_umbra + c.rejected_non_lambertian);
  EXPECT_LE(c.candidates + c.rejected_unusable, c.changed);
}

TEST(ShadowDetector, FindsMovingShadowNoiseFree) {
  SyntheticScene scene;
  ShadowDetector detector;
  const auto results = run(scene, 8, detector);
  EXPECT_FALSE(results[0].compared);
  EXPECT_FALSE(results[1].compared);
  for (int i = 2; i < 8; ++i) {
    ASSERT_TRUE(results[i].compared) << results[i].skip_reason;
    EXPECT_EQ(results[i].reference_index, i - 2);
    EXPECT_TRUE(results[i].direction_found);
    EXPECT_GT(results[i].blue_shift_direction[1], 0.0);  // towards blue
    EXPECT_LT(results[i].blue_shift_direction[0], 0.0);  // and away from red
    EXPECT_GT(results[i].counts.moving, 0);
    expect_counts_consistent(results[i].counts);
    EXPECT_EQ(results[i].counts.verified, static_cast<std::int64_t>(results[i].observations.size()));
  }
  const auto s = score(scene, results);
  EXPECT_GE(s.precision(), 0.99);
  EXPECT_GE(s.recall(), 0.95);
}

bool same_map(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(a != b) == 0;
}

TEST(ShadowDetector, RecycledMapsGiveTheSameResultsInTheSameBuffers) {
  // Every result dropped before the next frame: each frame is written over
  // the one before's maps (full of its shadow), and must read as the maps of
  // a detector whose every result is kept (so never recycled).
  SyntheticScene scene;
  ShadowDetector plain, recycling;
  std::vector<ShadowFrameResult> kept;
  const uchar* last_verified = nullptr;
  const uchar* last_classes = nullptr;
  int reused = 0;
  for (int i = 0; i < 8; ++i) {
    const auto f = scene.render(i, 1);
    kept.push_back(plain.process(scene.t(i), i, f.image, f.disparity));
    const ShadowFrameResult& want = kept.back();
    const ShadowFrameResult got = recycling.process(scene.t(i), i, f.image, f.disparity);
    ASSERT_EQ(got.compared, want.compared);
    if (!got.compared) continue;
    EXPECT_NE(got.verified.data, want.verified.data);
    EXPECT_TRUE(same_map(got.verified, want.verified)) << "frame " << i;
    EXPECT_TRUE(same_map(got.moving, want.moving)) << "frame " << i;
    EXPECT_TRUE(same_map(got.candidates, want.candidates)) << "frame " << i;
    EXPECT_TRUE(same_map(got.classification, want.classification)) << "frame " << i;
    EXPECT_EQ(got.counts.verified, want.counts.verified);
    EXPECT_GT(cv::countNonZero(got.verified), 0);
    if (last_verified != nullptr) {
      EXPECT_EQ(got.verified.data, last_verified) << "frame " << i;
      EXPECT_EQ(got.classification.data, last_classes) << "frame " << i;
      ++reused;
    }
    last_verified = got.verified.data;
    last_classes = got.classification.data;
  }
  EXPECT_EQ(reused, 5);  // frames 3..7
}

TEST(ShadowDetector, NeverReusesAMapSomeoneStillHolds) {
  SyntheticScene scene;
  ShadowDetector detector;
  ShadowFrameResult r;
  for (int i = 0; i < 3; ++i) {
    const auto f = scene.render(i, 1);
    r = detector.process(scene.t(i), i, f.image, f.disparity);
  }
  ASSERT_TRUE(r.compared);
  const cv::Mat kept = r.verified;  // a header sharing the buffer
  const cv::Mat before = kept.clone();
  const std::vector<const uchar*> unshared = {r.moving.data, r.candidates.data, r.classification.data};
  r = ShadowFrameResult();
  const auto f = scene.render(3, 1);
  const ShadowFrameResult next = detector.process(scene.t(3), 3, f.image, f.disparity);
  const std::vector<const uchar*> now = {next.verified.data, next.moving.data, next.candidates.data,
                                         next.classification.data};
  EXPECT_EQ(std::count(now.begin(), now.end(), kept.data), 0);  // never the shared buffer
  EXPECT_TRUE(same_map(kept, before));                          // which is untouched
  for (const uchar* old : unshared)                             // the unshared ones are reused
    EXPECT_EQ(std::count(now.begin(), now.end(), old), 1);
}

// The pipeline's frames and its shadow maps share one pool.
TEST(ShadowDetector, TakesItsMapsFromTheGivenPool) {
  SyntheticScene scene;
  const auto pool = std::make_shared<MatPool>(8);
  ShadowDetector detector({}, pool);
  ShadowFrameResult r;
  for (int i = 0; i < 3; ++i) {
    const auto f = scene.render(i, 1);
    r = detector.process(scene.t(i), i, f.image, f.disparity);
  }
  ASSERT_TRUE(r.compared);
  EXPECT_EQ(pool->size(), 4u);  // verified, moving, candidates, classification
  const uchar* verified = r.verified.data;
  r = ShadowFrameResult();
  // Free again: the next map of that size and type is one of the four.
  const cv::Mat again = pool->take(scene.render(0, 1).image.rgb.size(), CV_8UC1);
  EXPECT_EQ(again.data, verified);
}

TEST(ShadowDetector, ObservationsCarryTheIlluminationRatio) {
  SyntheticScene scene;
  scene.noise_dn = 1.0;
  ShadowDetector detector;
  const auto results = run(scene, 6, detector);
  const cv::Vec3f r = scene.r();
  for (int c = 0; c < 3; ++c) {
    std::vector<float> ratios;
    for (const auto& o : results[5].observations) ratios.push_back(o.shadow[c] / o.lit[c]);
    ASSERT_GT(ratios.size(), 500u);
    std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
    EXPECT_NEAR(ratios[ratios.size() / 2], r[c], 0.02) << "channel " << c;
  }
}

TEST(ShadowDetector, FindsShadowUnderSensorNoise) {
  SyntheticScene scene;
  scene.noise_dn = 2.0;
  ShadowDetector detector;
  const auto s = score(scene, run(scene, 10, detector));
  EXPECT_GE(s.precision(), 0.97);
  EXPECT_GE(s.recall(), 0.85);
}

// A grey wet patch appearing, at 1 and 3 DN of sensor noise.
class WetPatch : public ::testing::TestWithParam<double> {};
TEST_P(WetPatch, IsRejectedAsGrey) {
  SyntheticScene scene;
  scene.wet = true;
  scene.noise_dn = GetParam();
  ShadowDetector detector;
  const auto results = run(scene, 6, detector);
  // Frames 3 and 4 compare a wet patch with the dry ground 2 frames earlier.
  ShadowMaskAccumulator acc;
  for (int i = 3; i <= 4; ++i) {
    acc.add_wet(results[i].verified, scene.wet_mask(i));
    EXPECT_GT(results[i].counts.rejected_grey, 1000) << "frame " << i;
  }
  EXPECT_LE(acc.scores().wet_false_positive_rate(), 0.005);
  EXPECT_GE(score(scene, results).precision(), 0.97);
}
INSTANTIATE_TEST_SUITE_P(SensorNoise, WetPatch, ::testing::Values(1.0, 3.0));

class ExposureStep : public ::testing::TestWithParam<double> {};

TEST_P(ExposureStep, CreatesNoCandidatesAndIsCompensated) {
  const double step = GetParam();
  SyntheticScene scene;
  scene.occluder = false;
  scene.noise_dn = 1.0;
  scene.exposure = [step](int i) { return i >= 2 ? step : 1.0; };
  ShadowDetector detector;
  const auto results = run(scene, 3, detector);
  ASSERT_TRUE(results[2].compared);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(results[2].gain[c], step, 0.01 * step);
  const double pixels = scene.size.area();
  EXPECT_LT(results[2].counts.candidates, 0.002 * pixels);
  EXPECT_EQ(results[2].counts.verified, 0);
}

INSTANTIATE_TEST_SUITE_P(PlusMinusTenPercent, ExposureStep, ::testing::Values(0.9, 1.1));

TEST(ShadowDetector, ShadowUnderExposureStepKeepsRatio) {
  SyntheticScene scene;
  scene.exposure = [](int i) { return i >= 4 ? 1.1 : 1.0; };
  ShadowDetector detector;
  const auto results = run(scene, 5, detector);
  ASSERT_GT(results[4].observations.size(), 500u);
  double sum = 0;
  for (const auto& o : results[4].observations) sum += o.shadow[1] / o.lit[1];
  EXPECT_NEAR(sum / results[4].observations.size(), scene.r()[1], 0.02);
}

TEST(ShadowDetector, OvercastMovingObjectVerifiesNothing) {
  SyntheticScene scene;
  scene.sun = false;
  scene.noise_dn = 1.0;
  ShadowDetector detector;
  const auto results = run(scene, 6, detector);
  for (int i = 2; i < 6; ++i) {
    EXPECT_GT(results[i].counts.moving, 1000);
    EXPECT_EQ(results[i].counts.verified, 0) << "frame " << i;
  }
}

// The grey test per neighbourhood: at 1-3 DN of sensor noise one pixel's
// chromaticity shift is as large as the shadow's, the box mean's is not.
class NoisyShadow : public ::testing::TestWithParam<double> {};
TEST_P(NoisyShadow, IsFoundAtTheRegionLevel) {
  SyntheticScene scene;
  scene.noise_dn = GetParam();
  ShadowDetector detector;
  const auto results = run(scene, 10, detector);
  const auto s = score(scene, results);
  EXPECT_GE(s.precision(), 0.97) << "sigma " << GetParam() << " DN";
  EXPECT_GE(s.recall(), 0.85) << "sigma " << GetParam() << " DN";
  // Per pixel, the shift test would have rejected most: the box test keeps them.
  ShadowConfig per_pixel;
  per_pixel.grey_region_radius_px = 0;  // a 1 x 1 "box": the pixel alone
  per_pixel.min_region_candidates = 1;
  ShadowDetector alone(per_pixel);
  const auto s_alone = score(scene, run(scene, 10, alone));
  if (GetParam() >= 2.0) {
    EXPECT_LT(s_alone.recall(), s.recall() - 0.2) << "sigma " << GetParam();
  }
}
INSTANTIATE_TEST_SUITE_P(SensorNoise, NoisyShadow, ::testing::Values(1.0, 2.0, 3.0));

// An overcast sky's only "shadow": a moving object hides sky from the ground
// beside it, darkening it by a share that falls off with the distance and with
// a little blue shift. The umbra test rejects the frame's pixels as no_umbra.
TEST(ShadowDetector, GradedSkyOcclusionIsNoUmbra) {
  const cv::Size size(160, 120);
  auto frame = [&](bool occluded) {
    cv::Mat encoded(size, CV_8UC3);
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x) {
        const cv::Vec3f alb = SyntheticScene::albedo(x, y);
        // Darkening 0.6 at the object's foot (80, 60), falling linearly to 0 at 30 px;
        // what is left is bluer (light bounced off a blue object), so blue loses less.
        const float d = std::hypot(x - 80.0f, y - 60.0f);
        const float share = occluded ? std::max(0.0f, 0.6f * (1 - d / 30.0f)) : 0.0f;
        for (int c = 0; c < 3; ++c) {
          const float loss = share * (c == 2 ? 0.8f : c == 1 ? 1.0f : 1.1f);
          const float lin = 0.6f * alb[c] * (1 - std::min(loss, 0.95f));
          encoded.at<cv::Vec3b>(y, x)[c] =
              cv::saturate_cast<std::uint8_t>(std::lround(255 * encode_value(lin, {})));
        }
      }
    return linearise(encoded, CameraResponse{});
  };
  const cv::Mat disparity(size, CV_32F, cv::Scalar(10.0f));
  ShadowConfig config;
  config.min_votes = 10;
  ShadowDetector detector(config);
  SyntheticScene timing;
  detector.process(timing.t(0), 0, frame(false), disparity);
  detector.process(timing.t(1), 1, frame(false), disparity);
  const ShadowFrameResult r = detector.process(timing.t(2), 2, frame(true), disparity);
  ASSERT_TRUE(r.compared);
  EXPECT_EQ(r.counts.verified, 0) << "umbra share " << r.umbra_share;
  EXPECT_GT(r.counts.rejected_no_umbra, 0) << "the test must be what rejected it";
  EXPECT_LT(r.umbra_share, config.umbra_min_share);
  expect_counts_consistent(r.counts);
  // The same frame with the test off verifies the graded darkening.
  config.umbra_min_share = 0;
  ShadowDetector without(config);
  without.process(timing.t(0), 0, frame(false), disparity);
  without.process(timing.t(1), 1, frame(false), disparity);
  EXPECT_GT(without.process(timing.t(2), 2, frame(true), disparity).counts.verified, 0);
}

TEST(ShadowDetector, SkipsWithoutReferenceNearLag) {
  SyntheticScene scene;
  ShadowDetector detector;
  auto f = scene.render(0);
  auto r0 = detector.process(scene.t(0), 0, f.image, f.disparity);
  EXPECT_FALSE(r0.compared);
  EXPECT_FALSE(r0.skip_reason.empty());
  // 0.2 s later: nearest candidate (t - 0.5 s) is 0.3 s away, beyond the 0.1 s tolerance.
  const TimePoint t1 = scene.t(0) + std::chrono::milliseconds(200);
  auto r1 = detector.process(t1, 1, f.image, f.disparity);
  EXPECT_FALSE(r1.compared);
  EXPECT_NE(r1.skip_reason.find("no buffered frame"), std::string::npos) << r1.skip_reason;
  // 0.55 s after the first frame: within tolerance, compared against frame 0.
  auto r2 = detector.process(scene.t(0) + std::chrono::milliseconds(550), 2, f.image, f.disparity);
  EXPECT_TRUE(r2.compared);
  EXPECT_EQ(r2.reference_index, 0);
  // 10 s gap: nothing within tolerance.
  auto r3 = detector.process(scene.t(0) + std::chrono::seconds(10), 3, f.image, f.disparity);
  EXPECT_FALSE(r3.compared);
}

TEST(ShadowDetector, ResetForgetsFrames) {
  SyntheticScene scene;
  ShadowDetector detector;
  run(scene, 2, detector);
  EXPECT_EQ(detector.buffered_frames(), 2u);
  detector.reset();
  EXPECT_EQ(detector.buffered_frames(), 0u);
  auto f = scene.render(2);
  EXPECT_FALSE(detector.process(scene.t(2), 2, f.image, f.disparity).compared);
}

TEST(ShadowDetector, TimeGoingBackwardsEmptiesBuffer) {
  SyntheticScene scene;
  ShadowDetector detector;
  run(scene, 3, detector);
  auto f = scene.render(0);
  auto r = detector.process(scene.t(0), 0, f.image, f.disparity);
  EXPECT_FALSE(r.compared);
  EXPECT_NE(r.skip_reason.find("time not after"), std::string::npos) << r.skip_reason;
  EXPECT_EQ(detector.buffered_frames(), 1u);
}

TEST(ShadowDetector, MemoryIsBoundedAtHighFrameRate) {
  SyntheticScene scene;
  scene.size = {64, 48};
  scene.frame_interval_s = 0.01;
  scene.occluder = false;
  ShadowConfig config;
  config.max_buffered_frames = 8;
  ShadowDetector detector(config);
  const auto results = run(scene, 120, detector);
  EXPECT_LE(detector.buffered_frames(), 8u);
  EXPECT_TRUE(results.back().compared) << results.back().skip_reason;
  EXPECT_NEAR(seconds_between(results.back().reference_t, results.back().t), 0.5, 0.1);
}

TEST(ShadowDetector, NaNInputsStayFiniteAndUnverified) {
  SyntheticScene scene;
  ShadowDetector detector;
  const cv::Rect hole(40, 150, 200, 40);  // across the shadow's path
  for (int i = 0; i < 5; ++i) {
    auto f = scene.render(i);
    cv::Mat rgb = f.image.rgb.clone();
    rgb(hole).setTo(cv::Scalar::all(std::numeric_limits<float>::quiet_NaN()));
    // Odd frames: NaN flagged by linearise(); even frames: raw NaN, flags clear.
    LinearImage img = i % 2 ? linearise(rgb, CameraResponse{CameraResponse::Kind::Linear})
                            : LinearImage{rgb, f.image.flags};
    cv::Mat disp = f.disparity.clone();
    disp(cv::Rect(0, 200, 320, 20)).setTo(std::numeric_limits<float>::quiet_NaN());
    const auto r = detector.process(scene.t(i), i, img, disp);
    if (!r.compared) continue;
    EXPECT_EQ(cv::countNonZero(r.verified(hole)), 0);
    EXPECT_EQ(cv::countNonZero(r.verified(cv::Rect(0, 200, 320, 20))), 0);
    for (const auto& o : r.observations)
      for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isfinite(o.lit[c]) && std::isfinite(o.shadow[c]));
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isfinite(r.gain[c]));
    EXPECT_GT(r.counts.verified, 0);  // the rest of the shadow is still found
  }
}

TEST(ShadowDetector, AllSaturatedAndAllBlackFramesGiveNothing) {
  for (const float value : {1.0f, 0.0f}) {
    ShadowDetector detector;
    const cv::Mat enc(cv::Size(64, 48), CV_8UC3, cv::Scalar::all(value * 255));
    const LinearImage img = linearise(enc, CameraResponse{});
    const cv::Mat disp(enc.size(), CV_32F, cv::Scalar(5.0f));
    ShadowFrameResult r;
    for (int i = 0; i < 3; ++i)
      r = detector.process(TimePoint{} + std::chrono::milliseconds(250 * i), i, img, disp);
    ASSERT_TRUE(r.compared);
    EXPECT_EQ(r.counts.candidates, 0);
    EXPECT_EQ(r.counts.verified, 0);
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isfinite(r.gain[c]));
  }
}

TEST(ShadowDetector, RejectsBadInputs) {
  ShadowDetector detector;
  const LinearImage good{cv::Mat(48, 64, CV_32FC3, cv::Scalar::all(0.5)), cv::Mat::zeros(48, 64, CV_8UC1)};
  const cv::Mat disp(48, 64, CV_32F, cv::Scalar(5.0f));
  EXPECT_THROW(detector.process({}, 0, LinearImage{}, disp), InputError);
  EXPECT_THROW(detector.process({}, 0, LinearImage{good.rgb, cv::Mat()}, disp), InputError);
  EXPECT_THROW(detector.process({}, 0, good, cv::Mat(10, 10, CV_32F)), InputError);
  EXPECT_THROW(detector.process({}, 0, good, cv::Mat(48, 64, CV_16U)), InputError);
  EXPECT_NO_THROW(detector.process({}, 0, good, disp));
}

TEST(ShadowDetector, SizeChangeEmptiesBuffer) {
  ShadowDetector detector;
  const LinearImage a{cv::Mat(48, 64, CV_32FC3, cv::Scalar::all(0.5)), cv::Mat::zeros(48, 64, CV_8UC1)};
  const LinearImage b{cv::Mat(24, 32, CV_32FC3, cv::Scalar::all(0.5)), cv::Mat::zeros(24, 32, CV_8UC1)};
  detector.process({}, 0, a, cv::Mat(48, 64, CV_32F, cv::Scalar(1.0f)));
  const auto r = detector.process(TimePoint{} + std::chrono::milliseconds(500), 1, b,
                                  cv::Mat(24, 32, CV_32F, cv::Scalar(1.0f)));
  EXPECT_FALSE(r.compared);
  EXPECT_NE(r.skip_reason.find("size changed"), std::string::npos);
}

// An object whose lowest 3 rows have the ground's disparity (stereo noise hides
// the small depth difference of feet) and darken bluish like a shadow: without
// the margin they are verified; the density margin makes them unusable and
// keeps the shadow away from the object.
TEST(ShadowDetector, MovingDensityMarginRejectsObjectFeet) {
  const cv::Size size(160, 120);
  const cv::Vec3f r(0.30f, 0.34f, 0.42f);
  const cv::Rect shadow(10, 60, 40, 30), object(100, 10, 30, 70), feet(100, 74, 30, 3);
  auto frame = [&](bool now) {
    LinearImage im{cv::Mat(size, CV_32FC3), cv::Mat::zeros(size, CV_8UC1)};
    cv::Mat disp(size, CV_32F);
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x) {
        const cv::Vec3f a = test::SyntheticScene::albedo(x, y);
        cv::Vec3f c = a;
        float d = 8.0f + 0.05f * static_cast<float>(y);
        if (now && (shadow.contains({x, y}) || feet.contains({x, y})))
          c = cv::Vec3f(a[0] * r[0], a[1] * r[1], a[2] * r[2]);
        else if (now && object.contains({x, y})) {
          c = cv::Vec3f(0.2f, 0.12f, 0.06f);
          d = 30.0f;
        }
        im.rgb.at<cv::Vec3f>(y, x) = c;
        disp.at<float>(y, x) = d;
      }
    return std::make_pair(im, disp);
  };
  const auto [ref, dref] = frame(false);
  const auto [now, dnow] = frame(true);
  auto run_with = [&](int radius, int below = 0) {
    ShadowConfig c;
    c.moving_density_radius_px = radius;
    c.moving_margin_below_px = below;
    ShadowDetector d(c);
    d.process(TimePoint{}, 0, ref, dref);
    return d.process(TimePoint{} + std::chrono::milliseconds(500), 1, now, dnow);
  };
  const auto without = run_with(0);
  const auto with = run_with(6);
  EXPECT_GT(cv::countNonZero(without.verified(feet)), feet.area() / 2);
  EXPECT_EQ(cv::countNonZero(with.verified(feet)), 0);
  EXPECT_GT(cv::countNonZero(with.verified(shadow)), shadow.area() * 8 / 10);
  EXPECT_EQ(cv::countNonZero(with.verified(shadow)), cv::countNonZero(without.verified(shadow)));
  expect_counts_consistent(with.counts);
  // The margin below a depth change removes the feet too, and nothing else.
  const auto below = run_with(0, 4);
  EXPECT_EQ(cv::countNonZero(below.verified(feet)), 0);
  EXPECT_EQ(cv::countNonZero(below.verified(shadow)), cv::countNonZero(without.verified(shadow)));
}

// A hand-built pair of frames on the textured ground (disparity 8 + 0.05 y):
// `shadowed` pixels take the ratio r, `object` pixels the object's colour and
// disparity 30, and `disparity_offset` adds to the ground's disparity.
struct HandFrame {
  LinearImage image;
  cv::Mat disparity;
};
HandFrame hand_frame(const cv::Size& size, const std::function<bool(int, int)>& shadowed,
                     const std::function<bool(int, int)>& object,
                     const std::function<float(int, int)>& disparity_offset) {
  const cv::Vec3f r(0.30f, 0.34f, 0.42f);
  HandFrame f{{cv::Mat(size, CV_32FC3), cv::Mat::zeros(size, CV_8UC1)}, cv::Mat(size, CV_32F)};
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const cv::Vec3f a = test::SyntheticScene::albedo(x, y);
      cv::Vec3f c = a;
      float d = 8.0f + 0.05f * static_cast<float>(y) + disparity_offset(x, y);
      if (object(x, y)) {
        c = cv::Vec3f(0.2f, 0.12f, 0.06f);
        d = 30.0f;
      } else if (shadowed(x, y)) {
        c = cv::Vec3f(a[0] * r[0], a[1] * r[1], a[2] * r[2]);
      }
      f.image.rgb.at<cv::Vec3f>(y, x) = c;
      f.disparity.at<float>(y, x) = d;
    }
  return f;
}

TEST(ShadowDetector, HysteresisKeepsShadowEdgeJitterAndDropsTheFeet) {
  // The shadow shifts the stereo matches under it by 0.5 px (as a shadow edge
  // does to block matching); the object's feet stand on the ground and change
  // by 0.6 px, but they touch its body, which changes by ~20 px.
  const cv::Size size(160, 120);
  const cv::Rect shadow(10, 60, 40, 30), body(100, 10, 30, 64), feet(100, 74, 30, 4);
  const auto none = [](int, int) { return false; };
  const auto zero = [](int, int) { return 0.0f; };
  const HandFrame ref = hand_frame(size, none, none, zero);
  const HandFrame now = hand_frame(
      size,
      [&](int x, int y) {
        return shadow.contains({x, y}) || feet.contains({x, y});
      },
      [&](int x, int y) {
        return body.contains({x, y});
      },
      [&](int x, int y) {
        return shadow.contains({x, y}) ? 0.5f : feet.contains({x, y}) ? 0.6f : 0.0f;
      });
  auto run_with = [&](double strong) {
    ShadowConfig c;
    c.strong_disparity_change_px = strong;
    ShadowDetector d(c);
    d.process(TimePoint{}, 0, ref.image, ref.disparity);
    return d.process(TimePoint{} + std::chrono::milliseconds(500), 1, now.image, now.disparity);
  };
  const auto with = run_with(1.5), without = run_with(0);
  EXPECT_GT(cv::countNonZero(with.verified(shadow)), shadow.area() * 8 / 10);
  EXPECT_EQ(cv::countNonZero(with.verified(feet)), 0);
  EXPECT_EQ(cv::countNonZero(with.moving(shadow)), 0);
  EXPECT_EQ(cv::countNonZero(without.verified(shadow)), 0);  // all of it "moved"
  expect_counts_consistent(with.counts);
}

TEST(ShadowDetector, StaticDisparityKeepsThePixelsTheObjectLeft) {
  // The object stood on `left` in the reference frame and has moved on; its
  // shadow now falls where it stood. Against the reference frame's disparity
  // those pixels changed depth; against the static scene's they did not.
  const cv::Size size(160, 120);
  const cv::Rect left(20, 40, 30, 50), gone_to(110, 10, 30, 60);
  const auto zero = [](int, int) { return 0.0f; };
  const auto none = [](int, int) { return false; };
  const HandFrame ref = hand_frame(
      size, none,
      [&](int x, int y) {
        return left.contains({x, y});
      },
      zero);
  const HandFrame now = hand_frame(
      size,
      [&](int x, int y) {
        return left.contains({x, y});
      },
      [&](int x, int y) {
        return gone_to.contains({x, y});
      },
      zero);
  const HandFrame ground = hand_frame(size, none, none, zero);
  auto run_with = [&](const cv::Mat& static_disparity) {
    ShadowDetector d;
    d.process(TimePoint{}, 0, ref.image, ref.disparity, static_disparity);
    return d.process(TimePoint{} + std::chrono::milliseconds(500), 1, now.image, now.disparity,
                     static_disparity);
  };
  const auto with = run_with(ground.disparity), without = run_with({});
  EXPECT_EQ(cv::countNonZero(without.verified(left)), 0);
  EXPECT_GT(cv::countNonZero(with.moving(gone_to)), gone_to.area() * 9 / 10);
  EXPECT_EQ(cv::countNonZero(with.moving(left)), 0);
  // The object's own colour was in the reference frame there: those
  // "darkenings" carry the object's chromaticity, not the sky's, and the blue
  // shift vote decides; nothing about them is a depth change any more.
  EXPECT_THROW(run_with(cv::Mat(10, 10, CV_32F)), InputError);
}

// The textured ground (disparity 8 + 0.05 y) lit, then with each pixel's colour
// multiplied by factor(x, y) and its depth unchanged: shadows, partial shadows
// and albedo changes that stereo cannot see.
std::pair<HandFrame, HandFrame> factor_frames(const cv::Size& size,
                                              const std::function<cv::Vec3f(int, int)>& factor) {
  const auto none = [](int, int) { return false; };
  const auto zero = [](int, int) { return 0.0f; };
  HandFrame ref = hand_frame(size, none, none, zero);
  HandFrame now = hand_frame(size, none, none, zero);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const cv::Vec3f f = factor(x, y);
      cv::Vec3f& c = now.image.rgb.at<cv::Vec3f>(y, x);
      c = cv::Vec3f(c[0] * f[0], c[1] * f[1], c[2] * f[2]);
    }
  return {std::move(ref), std::move(now)};
}

ShadowFrameResult compare_pair(const std::pair<HandFrame, HandFrame>& frames, const ShadowConfig& config) {
  ShadowDetector d(config);
  d.process(TimePoint{}, 0, frames.first.image, frames.first.disparity);
  return d.process(TimePoint{} + std::chrono::milliseconds(500), 1, frames.second.image,
                   frames.second.disparity);
}

// Shoes darker and bluer than the asphalt they stand on, at its depth: their
// chromaticity moves along the shadows' blue direction (the direction test
// verifies them), but their sun/sky ratio point is far from the shadows'
// (y = 1/f - 1: (7.3, 5.7, 2.3) against the shadow's (2.3, 1.9, 1.4), so
// log(y_B / y_G) is -0.89 against -0.34).
TEST(ShadowDetector, RatioVoteRejectsABlueShiftedAlbedoChange) {
  const cv::Size size(160, 120);
  const cv::Rect shadow(10, 60, 40, 30), shoes(100, 74, 30, 6);
  const cv::Vec3f r(0.30f, 0.34f, 0.42f), shoe(0.12f, 0.15f, 0.30f);
  const auto frames = factor_frames(size, [&](int x, int y) {
    if (shadow.contains({x, y})) return r;
    if (shoes.contains({x, y})) return shoe;
    return cv::Vec3f(1, 1, 1);
  });
  ShadowConfig direction_only;
  direction_only.ratio_tolerance = 0;
  const auto before = compare_pair(frames, direction_only);
  const auto with = compare_pair(frames, ShadowConfig{});
  EXPECT_GT(cv::countNonZero(before.verified(shoes)), shoes.area() * 9 / 10);
  EXPECT_FALSE(before.ratio_found);
  EXPECT_EQ(cv::countNonZero(with.verified(shoes)), 0);
  EXPECT_GE(with.counts.rejected_off_ratio, shoes.area() * 9 / 10);
  EXPECT_EQ(cv::countNonZero(with.verified(shadow)), cv::countNonZero(before.verified(shadow)));
  EXPECT_GT(cv::countNonZero(with.verified(shadow)), shadow.area() * 9 / 10);
  ASSERT_TRUE(with.ratio_found);
  EXPECT_NEAR(with.sun_sky_ratio[1], std::log((1 / r[2] - 1) / (1 / r[1] - 1)), 0.01);
  EXPECT_NEAR(with.sun_sky_ratio[0], std::log((1 / r[0] - 1) / (1 / r[1] - 1)), 0.01);
  expect_counts_consistent(with.counts);
  const cv::Mat classes = with.classification(shoes);
  EXPECT_EQ(cv::countNonZero(classes == static_cast<int>(ShadowPixelClass::kOffRatio)), shoes.area());
}

// A walker on the ground, seen by a coarse matcher: its body stands at the
// depth of its contact row (disparity 13 = the ground's at row 100) and is a
// strong depth change from row 70 up; its legs (rows 88-99) have taken the
// ground's disparity, as a half-resolution matcher blends them. The legs are
// darker and bluer than the ground, more of them than of the shadow beside
// the walker: if they voted, their sun/sky ratio would win and the shadow
// would be rejected. At the contact the object and the surface are less than
// the strong change apart, and the legs look like the body above them: they
// do not vote, and fail the shadow's ratio.
TEST(ShadowDetector, ObjectPixelsAtItsContactDoNotWinTheVote) {
  const cv::Size size(160, 120);
  const cv::Rect body(100, 10, 30, 78), legs(100, 88, 30, 12), shadow(30, 88, 28, 12);
  const cv::Vec3f trousers(0.012f, 0.015f, 0.030f), r(0.30f, 0.34f, 0.42f);
  const auto none = [](int, int) { return false; };
  const auto zero = [](int, int) { return 0.0f; };
  const HandFrame ref = hand_frame(size, none, none, zero);
  HandFrame now = hand_frame(size, none, none, zero);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      cv::Vec3f& c = now.image.rgb.at<cv::Vec3f>(y, x);
      if (body.contains({x, y})) {
        c = trousers;
        now.disparity.at<float>(y, x) = 8.0f + 0.05f * 100.0f;
      } else if (legs.contains({x, y})) {
        c = trousers;  // the ground's disparity, kept by hand_frame
      } else if (shadow.contains({x, y})) {
        c = cv::Vec3f(c[0] * r[0], c[1] * r[1], c[2] * r[2]);
      }
    }
  ShadowDetector d;
  d.process(TimePoint{}, 0, ref.image, ref.disparity);
  const auto out = d.process(TimePoint{} + std::chrono::milliseconds(500), 1, now.image, now.disparity);
  EXPECT_GT(cv::countNonZero(out.candidates(legs)), legs.area() * 9 / 10);  // they pass the depth test
  EXPECT_GT(cv::countNonZero(out.candidates(legs)), shadow.area());
  EXPECT_EQ(cv::countNonZero(out.verified(legs)), 0);
  EXPECT_GT(cv::countNonZero(out.verified(shadow)), shadow.area() * 8 / 10);
  ASSERT_TRUE(out.ratio_found);
  EXPECT_NEAR(out.sun_sky_ratio[1], std::log((1 / r[2] - 1) / (1 / r[1] - 1)), 0.02);
  expect_counts_consistent(out.counts);
}

// The right view of a hand-built frame: the left one seen from the right
// camera, right(x - d) = left(x) with d the ground's disparity rounded, so a
// diffuse world looks alike in both; `glossy` pixels of `left_lit` replace
// the left's there (a reflection that darkened only as the left camera sees it).
cv::Mat right_view_of(const HandFrame& left, const HandFrame& left_lit, const cv::Rect& glossy) {
  cv::Mat right(left.image.rgb.size(), CV_32FC3, cv::Scalar::all(0.2));
  for (int y = 0; y < right.rows; ++y)
    for (int x = 0; x < right.cols; ++x) {
      const int d = static_cast<int>(std::lround(left.disparity.at<float>(y, x)));
      if (x - d < 0) continue;
      const HandFrame& source = glossy.contains({x, y}) ? left_lit : left;
      right.at<cv::Vec3f>(y, x - d) = source.image.rgb.at<cv::Vec3f>(y, x);
    }
  return right;
}

// A glossy patch darkens in the left view as a shadow would (the same ratio)
// but not in the right one: it is not a diffuse surface, and is kept out of
// the evidence as non_lambertian. A real shadow darkens alike in both views
// and stays verified.
TEST(ShadowDetector, GlossyPatchThatDiffersBetweenViewsIsNonLambertian) {
  const cv::Size size(160, 120);
  const cv::Rect shadow(10, 60, 40, 30), glossy(100, 60, 40, 30), none_rect;
  const cv::Vec3f r(0.30f, 0.34f, 0.42f);
  const auto frames = factor_frames(size, [&](int x, int y) {
    return shadow.contains({x, y}) || glossy.contains({x, y}) ? r : cv::Vec3f(1, 1, 1);
  });
  const HandFrame& ref = frames.first;
  const HandFrame& now = frames.second;
  const cv::Mat right_ref = right_view_of(ref, ref, none_rect);
  auto run_with = [&](const cv::Mat& right_now, const cv::Mat& right_then) {
    ShadowDetector d;
    d.process(TimePoint{}, 0, ref.image, ref.disparity, {}, right_then);
    return d.process(TimePoint{} + std::chrono::milliseconds(500), 1, now.image, now.disparity, {},
                     right_now);
  };
  const auto without = run_with({}, {});
  const auto diffuse = run_with(right_view_of(now, ref, none_rect), right_ref);
  const auto glossy_run = run_with(right_view_of(now, ref, glossy), right_ref);
  EXPECT_GT(cv::countNonZero(without.verified(glossy)), glossy.area() * 9 / 10);
  // Both views alike: the right view changes nothing.
  EXPECT_EQ(cv::countNonZero(diffuse.verified != without.verified), 0);
  EXPECT_EQ(diffuse.counts.rejected_non_lambertian, 0);
  // The glossy patch leaves the evidence, the shadow stays.
  EXPECT_EQ(cv::countNonZero(glossy_run.verified(glossy)), 0);
  const cv::Mat classes = glossy_run.classification(glossy);
  EXPECT_GT(cv::countNonZero(classes == static_cast<int>(ShadowPixelClass::kNonLambertian)),
            glossy.area() * 9 / 10);
  EXPECT_EQ(cv::countNonZero(glossy_run.verified(shadow)), cv::countNonZero(without.verified(shadow)));
  EXPECT_GT(glossy_run.counts.rejected_non_lambertian, glossy.area() * 9 / 10);
  expect_counts_consistent(glossy_run.counts);
}

// A candidate whose right pixel showed something nearer in either frame (the
// object, hiding the surface from the right camera) is not judged by it.
TEST(ShadowDetector, RightViewHiddenByANearerObjectIsNoEvidence) {
  const cv::Size size(160, 120);
  const cv::Rect shadow(10, 60, 40, 30), object(52, 55, 10, 40);
  const cv::Vec3f r(0.30f, 0.34f, 0.42f);
  auto frames = factor_frames(size, [&](int x, int y) {
    return shadow.contains({x, y}) ? r : cv::Vec3f(1, 1, 1);
  });
  HandFrame& now = frames.second;
  // The object stands just right of the shadow, 30 px of disparity: in the
  // right view it covers the shadow's right part (x - 30 over x - d).
  for (int y = object.y; y < object.br().y; ++y)
    for (int x = object.x; x < object.br().x; ++x) {
      now.image.rgb.at<cv::Vec3f>(y, x) = cv::Vec3f(0.9f, 0.9f, 0.9f);
      now.disparity.at<float>(y, x) = 30.0f;
    }
  // Written left to right, the object (x - 30 = 22..31) overwrites the
  // ground that maps there (x - 12 or so: x = 34..43).
  const cv::Mat right_now = right_view_of(now, now, {});
  ShadowDetector d;
  d.process(TimePoint{}, 0, frames.first.image, frames.first.disparity, {},
            right_view_of(frames.first, frames.first, {}));
  const auto out =
      d.process(TimePoint{} + std::chrono::milliseconds(500), 1, now.image, now.disparity, {}, right_now);
  const cv::Rect hidden(35, 60, 8, 30);  // within the shadow, its right pixel is the object's
  EXPECT_EQ(out.counts.rejected_non_lambertian, 0);
  EXPECT_GT(cv::countNonZero(out.verified(shadow & hidden)), (shadow & hidden).area() * 8 / 10);
}

// A grey darkening (wet ground, x0.6 in every channel) right beside a
// shadow: the grey test's wider box around a wet pixel at the boundary holds
// shadow pixels, and their mean shift is a shadow's; the wet pixel's own small
// box is grey, so it stays grey. (Its sun/sky ratio point, (0, 0), lies within
// the ratio tolerance of this shadow's: only the grey test stops it.)
TEST(ShadowDetector, GreyPatchBesideAShadowStaysGrey) {
  const cv::Size size(160, 120);
  const cv::Rect shadow(10, 60, 40, 30), wet(50, 60, 40, 30);
  const cv::Vec3f r(0.30f, 0.34f, 0.42f);
  const auto frames = factor_frames(size, [&](int x, int y) {
    if (shadow.contains({x, y})) return r;
    if (wet.contains({x, y})) return cv::Vec3f(0.6f, 0.6f, 0.6f);
    return cv::Vec3f(1, 1, 1);
  });
  const auto out = compare_pair(frames, ShadowConfig{});
  // Within the small box's radius (3 px) of the shadow the boxes mix; beyond
  // it no wet pixel may pass (the wider box, 6 px, reaches further).
  const cv::Rect beyond(wet.x + 4, wet.y, wet.width - 4, wet.height);
  EXPECT_EQ(cv::countNonZero(out.verified(beyond)), 0);
  EXPECT_EQ(cv::countNonZero(out.classification(beyond) == static_cast<int>(ShadowPixelClass::kGrey)),
            beyond.area());
  EXPECT_GT(cv::countNonZero(out.verified(shadow)), shadow.area() * 8 / 10);
  expect_counts_consistent(out.counts);
}

// A shadow with a 2 px rim where the sun is partly hidden (lit fraction f:
// r_rim = r + f (1 - r)). With f = 0.7 the rim darkens by 0.3 of the full
// shadow and is dropped as penumbra; with f = 0.3 (0.7 of it) it is kept.
TEST(ShadowDetector, PenumbraKeepsPixelsDarkenedLikeTheFullShadow) {
  const cv::Size size(160, 120);
  const cv::Rect outer(20, 40, 60, 40), inner(22, 42, 56, 36);
  const cv::Vec3f r(0.30f, 0.34f, 0.42f);
  auto frames_with_rim = [&](float lit_fraction) {
    return factor_frames(size, [&](int x, int y) {
      if (inner.contains({x, y})) return r;
      if (outer.contains({x, y})) return r + lit_fraction * (cv::Vec3f(1, 1, 1) - r);
      return cv::Vec3f(1, 1, 1);
    });
  };
  cv::Mat rim = cv::Mat::zeros(size, CV_8UC1);
  rim(outer).setTo(255);
  rim(inner).setTo(0);
  const int rim_area = cv::countNonZero(rim);
  auto verified_on_rim = [&](const ShadowFrameResult& res) {
    cv::Mat both;
    cv::bitwise_and(res.verified, rim, both);
    return cv::countNonZero(both);
  };
  const auto mostly_lit = frames_with_rim(0.7f);
  ShadowConfig no_penumbra_test;
  no_penumbra_test.penumbra_fraction = 0;
  EXPECT_GT(verified_on_rim(compare_pair(mostly_lit, no_penumbra_test)), rim_area * 9 / 10);
  const auto dropped = compare_pair(mostly_lit, ShadowConfig{});
  EXPECT_EQ(verified_on_rim(dropped), 0);
  EXPECT_GE(dropped.counts.rejected_penumbra, rim_area * 9 / 10);
  EXPECT_GT(cv::countNonZero(dropped.verified(inner)), inner.area() * 9 / 10);
  expect_counts_consistent(dropped.counts);
  const auto mostly_shadowed = compare_pair(frames_with_rim(0.3f), ShadowConfig{});
  EXPECT_GT(verified_on_rim(mostly_shadowed), rim_area * 9 / 10);
}

TEST(ShadowConfig, ValidationNamesTheField) {
  ShadowConfig c;
  EXPECT_NO_THROW(validate(c));
  c.lag_tolerance_s = 0.6;
  try {
    validate(c);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lag_tolerance_s"), std::string::npos);
  }
  c = ShadowConfig{};
  c.angle_tolerance_deg = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ShadowDetector{c}, InputError);
  // One field out of range, the rest default: validate() throws.
  const auto rejects = [](const std::function<void(ShadowConfig&)>& set) {
    ShadowConfig bad;
    set(bad);
    EXPECT_THROW(validate(bad), InputError);
  };
  rejects([](ShadowConfig& b) { b.disparity_noise_quantile = 1.0; });
  rejects([](ShadowConfig& b) { b.moving_density_max = -0.1; });
  rejects([](ShadowConfig& b) { b.moving_density_radius_px = 33; });
  rejects([](ShadowConfig& b) { b.ratio_tolerance = -0.1; });
  rejects([](ShadowConfig& b) { b.penumbra_fraction = 1.0; });
  rejects([](ShadowConfig& b) { b.penumbra_radius_px = 0; });
}

}  // namespace
}  // namespace probeless

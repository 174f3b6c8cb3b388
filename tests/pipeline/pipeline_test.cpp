// The whole pipeline on small synthetic recordings made in the test.
#include "probeless/pipeline.hpp"

#include "probeless/pipeline_config.hpp"
#include "probeless/recording.hpp"
#include "probeless/synth.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace probeless;

namespace {

SynthConfig small_scene() {
  SynthConfig c;
  c.width = 240;
  c.height = 180;
  c.frames = 6;
  c.sky_samples = 36;
  c.occluder_sky_samples = 16;
  return c;
}

bool finite(const Illumination& il) {
  for (double v : il.sun_irradiance)
    if (!std::isfinite(v)) return false;
  for (double v : il.sky_irradiance)
    if (!std::isfinite(v)) return false;
  for (float v : il.sh_enu)
    if (!std::isfinite(v)) return false;
  return std::isfinite(il.confidence) && std::isfinite(il.shadow_intensity) && std::isfinite(il.age_s);
}

}  // namespace

TEST(Pipeline, SyntheticSceneEndToEnd) {
  test::TempDir tmp;
  write_synthetic_recording(tmp.path(), small_scene());
  const RecordingReader reader(tmp.path());
  PipelineConfig config = preset_config("fast");
  Pipeline pipeline(reader.rig(), config);
  int compared = 0;
  for (std::size_t i = 0; i < reader.size(); ++i) {
    const FrameReport r = pipeline.process(reader.load(i));
    EXPECT_TRUE(r.warning.empty()) << r.warning;
    EXPECT_TRUE(finite(r.illumination)) << "frame " << i;
    EXPECT_EQ(r.illumination.frame_index, static_cast<std::int64_t>(i));
    for (const char* stage :
         {"linearise", "disparity", "geometry", "vsky", "sun", "shadow", "samples", "estimate", "total"})
      EXPECT_TRUE(r.timings_ms.count(stage)) << stage;
    EXPECT_TRUE(r.illumination.sun_above_horizon);
    EXPECT_NEAR(cv::norm(r.illumination.sun_direction_enu), 1.0, 1e-9);
    // The camera-frame direction is the world direction seen from the camera.
    const cv::Vec3d cam = reader.rig().pose.R_world_from_camera.t() * r.illumination.sun_direction_enu;
    EXPECT_LT(cv::norm(cam - r.illumination.sun_direction_camera), 1e-6);
    if (pipeline.last_shadows().compared) ++compared;
    EXPECT_FALSE(pipeline.last_geometry().depth.empty());
  }
  // 0.25 s frames and a 0.5 s lag: frames 2.. are differenced.
  EXPECT_EQ(compared, static_cast<int>(reader.size()) - 2);
}

// The non-uniform sky is published only on evidence the samples carry: under
// a uniform sky (interreflection and the walker's light included) at most a
// fifth of the sun frames may choose it (docs/estimator.md, "Why
// bright-horizon's sky is not chosen").
TEST(Pipeline, AUniformSyntheticSkyStaysUniform) {
  test::TempDir tmp;
  SynthConfig c = small_scene();
  c.frames = 10;
  ASSERT_EQ(c.sky_horizon, 0.0);
  ASSERT_EQ(c.sky_circumsolar, 0.0);
  write_synthetic_recording(tmp.path(), c);
  const RecordingReader reader(tmp.path());
  Pipeline pipeline(reader.rig(), preset_config("fast"));
  int sun = 0, non_uniform = 0;
  for (std::size_t i = 0; i < reader.size(); ++i) {
    const Illumination il = pipeline.process(reader.load(i)).illumination;
    if (il.model != LightModel::SunUniformSky && il.model != LightModel::SunGradientSky) continue;
    ++sun;
    non_uniform += il.model == LightModel::SunGradientSky ? 1 : 0;
  }
  ASSERT_GE(sun, 6);  // frames 2.. are differenced and see the walker's shadow
  EXPECT_LE(non_uniform * 5, sun) << non_uniform << " of " << sun << " sun frames";
}

TEST(Pipeline, BadFramesGiveAWarningAndAStaleEstimate) {
  test::TempDir tmp;
  write_synthetic_recording(tmp.path(), small_scene());
  const RecordingReader reader(tmp.path());
  Pipeline pipeline(reader.rig(), preset_config("fast"));
  Frame good = reader.load(0);
  EXPECT_TRUE(pipeline.process(good).warning.empty());

  Frame small = reader.load(1);
  small.left = cv::Mat(10, 10, CV_8UC3, cv::Scalar::all(7));
  FrameReport r = pipeline.process(small);
  EXPECT_NE(r.warning.find("size"), std::string::npos) << r.warning;
  EXPECT_TRUE(r.illumination.stale);

  Frame nan_disp = reader.load(2);
  nan_disp.disparity = cv::Mat(nan_disp.left.size(), CV_32F, cv::Scalar(NAN));
  r = pipeline.process(nan_disp);  // all-invalid camera disparity: no geometry, still finite
  EXPECT_TRUE(finite(r.illumination));

  Frame nan_pan = reader.load(3);
  nan_pan.pan_deg = NAN;
  r = pipeline.process(nan_pan);
  EXPECT_NE(r.warning.find("pan/tilt"), std::string::npos);

  Frame float_nan = reader.load(4);
  float_nan.left.convertTo(float_nan.left, CV_32FC3, 1.0 / 255);
  float_nan.right.convertTo(float_nan.right, CV_32FC3, 1.0 / 255);
  float_nan.left.at<cv::Vec3f>(5, 5) = {NAN, INFINITY, -1};
  r = pipeline.process(float_nan);
  EXPECT_TRUE(finite(r.illumination));
}

TEST(Pipeline, APanTiltMoveIsNeverDifferencedAcross) {
  test::TempDir tmp;
  write_synthetic_recording(tmp.path(), small_scene());
  const RecordingReader reader(tmp.path());
  Pipeline pipeline(reader.rig(), preset_config("fast"));
  for (std::size_t i = 0; i < reader.size(); ++i) {
    Frame f = reader.load(i);
    f.pan_deg = i < 3 ? 0.0 : 15.0;  // the head turns between frames 2 and 3
    f.tilt_deg = 0.0;
    pipeline.process(f);
    const bool compared = pipeline.last_shadows().compared;
    if (i == 2) {
      EXPECT_TRUE(compared);
    }
    if (i == 3 || i == 4) {
      EXPECT_FALSE(compared) << "frame " << i << " was differenced against a frame from before the move";
    }
  }
}

TEST(Pipeline, AFrameAfterASourceGapIsNeverDifferencedAcross) {
  test::TempDir tmp;
  write_synthetic_recording(tmp.path(), small_scene());
  const RecordingReader reader(tmp.path());
  Pipeline pipeline(reader.rig(), preset_config("fast"));
  for (std::size_t i = 0; i < reader.size(); ++i) {
    Frame f = reader.load(i);
    f.after_gap = i == 3;  // the camera was lost and reopened before frame 3
    pipeline.process(f);
    const bool compared = pipeline.last_shadows().compared;
    if (i == 2) {
      EXPECT_TRUE(compared);
    }
    if (i == 3 || i == 4) {
      EXPECT_FALSE(compared) << "frame " << i << " was differenced against a frame from before the gap";
    }
  }
}

TEST(Pipeline, ReconfigureAppliesLiveAndRejectsInvalid) {
  test::TempDir tmp;
  write_synthetic_recording(tmp.path(), small_scene());
  const RecordingReader reader(tmp.path());
  Pipeline pipeline(reader.rig(), preset_config("fast"));
  PipelineConfig c = preset_config("fast");
  c.shadow_lag_s = 0.25;
  EXPECT_NE(pipeline.reconfigure(c).find("shadow"), std::string::npos);
  PipelineConfig bad = c;
  bad.disparity_method = "magic";
  EXPECT_THROW(pipeline.reconfigure(bad), std::invalid_argument);
  EXPECT_TRUE(pipeline.process(reader.load(0)).warning.empty());
}

// A reload (SIGHUP) that changes no estimator knob keeps the evidence window
// and the held estimate: the reports go on exactly as without it.
TEST(Pipeline, ReconfigureWithoutEstimatorChangesKeepsTheEvidence) {
  test::TempDir tmp;
  write_synthetic_recording(tmp.path(), small_scene());
  const RecordingReader reader(tmp.path());
  const PipelineConfig c = preset_config("fast");
  Pipeline plain(reader.rig(), c), reloaded(reader.rig(), c);
  for (std::size_t i = 0; i < reader.size(); ++i) {
    const Frame f = reader.load(i);
    if (i == 4) {
      EXPECT_EQ(reloaded.reconfigure(c), "") << "nothing changed, nothing may be reset";
    }
    const Illumination a = plain.process(f).illumination, b = reloaded.process(f).illumination;
    EXPECT_EQ(a.model, b.model) << "frame " << i;
    EXPECT_EQ(a.votes, b.votes) << "frame " << i;
    for (int ch = 0; ch < 3; ++ch)
      EXPECT_EQ(a.ratio_sun_over_sky[ch], b.ratio_sun_over_sky[ch]) << "frame " << i;
  }
  PipelineConfig window = c;
  window.temporal_window_s = c.temporal_window_s + 1;
  EXPECT_NE(reloaded.reconfigure(window).find("estimator evidence"), std::string::npos);
}

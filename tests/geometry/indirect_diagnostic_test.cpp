// The indirect-light term G against the courtyard demo's truth. The camera
// constant is known there (linear pixel = K * Cycles radiance), so the sky and
// sun terms of the shadow ratio are exact in camera units:
//   S = K * E_sky_horizontal,  U = K * E_sun_perp,
//   r_obs     = P_shadow / P_sun                      (frame i vs frame i-2)
//   r_pred(0) = V_s S / (V_l S + (n.s) U)
//   r_pred(G) = (V_s S + G_s) / (V_l S + (n.s) U + G_l)
// with V and G gathered on truth depth, normals and images of each frame.
// The renders carry up to 3 diffuse bounces, so r_obs / r_pred(0) > 1 by the
// interreflected share and r_obs / r_pred(G) should be 1 within a few percent.
// The figures are printed (docs/geometry.md quotes them).
#include "probeless/geometry.hpp"
#include "probeless/recording.hpp"
#include "probeless/response.hpp"
#include "test_support.hpp"

#include <nlohmann/json.hpp>
#include "probeless/image_file.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace probeless {
namespace {

std::string frame_png(const char* folder, int i) {
  char name[64];
  std::snprintf(name, sizeof name, "truth/%s/%06d.png", folder, i);
  return name;
}

struct TruthFrame {
  cv::Mat linear, depth, normals, dynamic_shadow, occluder;
};

struct Courtyard {
  std::filesystem::path dir;
  RecordingReader reader;
  double K = 0;
  cv::Vec3d E_sky, E_sun, sun;
  cv::Mat static_vsky;
  explicit Courtyard(const std::filesystem::path& d) : dir(d), reader(d) {
    static_vsky = decode_truth_vsky(read("truth/vsky.png"));
    std::ifstream in(d / "truth.json");
    const auto t = nlohmann::json::parse(in);
    K = t.at("exposure").at("K").get<double>();
    for (int c = 0; c < 3; ++c) {
      E_sky[c] = t.at("E_sky_horizontal_rgb").at(c).get<double>();
      E_sun[c] = t.at("E_sun_perp_rgb").at(c).get<double>();
      sun[c] = t.at("sun_direction_enu").at(c).get<double>();
    }
  }
  cv::Mat read(const std::string& f) const { return probeless::read_png(dir / f); }
  TruthFrame frame(int i) const {
    TruthFrame f;
    f.linear = linearise(reader.load(static_cast<std::size_t>(i)).left, reader.rig().camera.response).rgb;
    f.depth = decode_truth_depth_mm(read(frame_png("depth_mm", i)));
    f.normals = decode_truth_normal(read(frame_png("normal", i)));
    f.occluder = read(frame_png("occluder", i));
    if (i >= 2) f.dynamic_shadow = read(frame_png("dynamic_shadow", i));
    return f;
  }
  const CameraIntrinsics& cam() const { return reader.rig().camera; }
  const Pose& pose() const { return reader.rig().pose; }
};

struct Spread {
  double p25 = NAN, median = NAN, p75 = NAN;
  std::size_t n = 0;
};
Spread spread(std::vector<double> v) {
  Spread s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto q = [&](double f) { return v[static_cast<std::size_t>(f * static_cast<double>(v.size() - 1))]; };
  s.p25 = q(0.25);
  s.median = q(0.5);
  s.p75 = q(0.75);
  return s;
}

// Per surface class and channel: r_obs / r_pred without and with G, and the
// needed versus the gathered G (as shares of S, for G_l = G_s).
struct Figures {
  std::array<std::vector<double>, 3> ratio_no_g, ratio_g, needed_g, gathered_g;
  std::vector<double> v_shadowed, v_lit, v_truth;
};

struct Diagnosis {
  Figures ground, wall;
};

Diagnosis diagnose(const Courtyard& demo, const VskyConfig& vc) {
  Diagnosis d;
  for (int i = 2; i < static_cast<int>(demo.reader.size()); ++i) {
    const TruthFrame now = demo.frame(i), lit = demo.frame(i - 2);
    std::vector<cv::Point> px;
    for (int y = 0; y < now.depth.rows; ++y)
      for (int x = 0; x < now.depth.cols; ++x)
        if (now.dynamic_shadow.at<uchar>(y, x) && !now.occluder.at<uchar>(y, x) &&
            !lit.occluder.at<uchar>(y, x) && (x + y) % 3 == 0)
          px.push_back({x, y});
    const auto gs = gather_hemisphere(px, now.depth, now.normals, now.linear, demo.cam(), demo.pose(), vc);
    const auto gl = gather_hemisphere(px, lit.depth, lit.normals, lit.linear, demo.cam(), demo.pose(), vc);
    for (std::size_t k = 0; k < px.size(); ++k) {
      const cv::Vec3f n = now.normals.at<cv::Vec3f>(px[k]);
      const double ns = n.dot(cv::Vec3f(demo.sun));
      if (!(ns > 0.05) || !std::isfinite(gs[k].vsky) || !std::isfinite(gl[k].vsky)) continue;
      Figures* f = n[2] > 0.9f ? &d.ground : (std::abs(n[2]) < 0.1f ? &d.wall : nullptr);
      if (!f) continue;
      f->v_shadowed.push_back(gs[k].vsky);
      f->v_lit.push_back(gl[k].vsky);
      f->v_truth.push_back(demo.static_vsky.at<float>(px[k]));
      const cv::Vec3f ps = now.linear.at<cv::Vec3f>(px[k]), pl = lit.linear.at<cv::Vec3f>(px[k]);
      for (int c = 0; c < 3; ++c) {
        const double S = demo.K * demo.E_sky[c], U = demo.K * demo.E_sun[c];
        if (!(pl[c] > 1e-3)) continue;
        const double r_obs = ps[c] / pl[c];
        const double r0 = gs[k].vsky * S / (gl[k].vsky * S + ns * U);
        const double rg =
            (gs[k].vsky * S + gs[k].indirect[c]) / (gl[k].vsky * S + ns * U + gl[k].indirect[c]);
        // r = (V_s S + G) / (V_l S + nsU + G)  =>  G = (r (V_l S + nsU) - V_s S) / (1 - r)
        const double needed = (r_obs * (gl[k].vsky * S + ns * U) - gs[k].vsky * S) / (1 - r_obs);
        f->ratio_no_g[c].push_back(r_obs / r0);
        f->ratio_g[c].push_back(r_obs / rg);
        f->needed_g[c].push_back(needed / S);
        f->gathered_g[c].push_back(0.5 * (gs[k].indirect[c] + gl[k].indirect[c]) / S);
      }
    }
  }
  return d;
}

void print(const char* name, const Figures& f) {
  const char* ch = "RGB";
  std::printf("%-6s V median: shadowed %.3f  lit %.3f  static truth %.3f\n", name,
              spread(f.v_shadowed).median, spread(f.v_lit).median, spread(f.v_truth).median);
  for (int c = 0; c < 3; ++c) {
    const Spread a = spread(f.ratio_no_g[c]), b = spread(f.ratio_g[c]), ng = spread(f.needed_g[c]),
                 gg = spread(f.gathered_g[c]);
    std::printf(
        "%-6s %c n=%5zu  r_obs/r_pred(G=0) %.3f [%.3f %.3f]  r_obs/r_pred(G) %.3f [%.3f %.3f]  "
        "G/S needed %.3f gathered %.3f\n",
        name, ch[c], a.n, a.median, a.p25, a.p75, b.median, b.p25, b.p75, ng.median, gg.median);
  }
}

double median_of(const std::vector<double>& v) { return spread(v).median; }

TEST(IndirectDiagnostic, GatheredIndirectLightExplainsTheObservedShadowRatios) {
  PROBELESS_REQUIRE_DEMO(dir);
  const Courtyard demo(dir);
  VskyConfig vc;
  vc.directions = 64;
  vc.steps = 24;
  const Diagnosis d = diagnose(demo, vc);
  print("ground", d.ground);
  print("wall", d.wall);
  ASSERT_GT(d.ground.ratio_g[0].size(), 500u);
  for (int c = 0; c < 3; ++c) {
    // Without G the observed ratio exceeds the prediction (interreflection)...
    EXPECT_GT(median_of(d.ground.ratio_no_g[c]), 1.0) << c;
    // ...and with G it is explained within a few percent (1.06/1.04/1.02
    // reached: G still falls short near the wall foot, see docs/geometry.md).
    EXPECT_NEAR(median_of(d.ground.ratio_g[c]), 1.0, 0.08) << c;
    EXPECT_NEAR(median_of(d.wall.ratio_g[c]), 1.0, 0.05) << c;
    EXPECT_LT(std::abs(median_of(d.ground.ratio_g[c]) - 1), 0.5 * (median_of(d.ground.ratio_no_g[c]) - 1))
        << c;
  }
}

TEST(IndirectDiagnostic, SkyViewFactorOfTheStaticSceneFromTruthDepth) {
  PROBELESS_REQUIRE_DEMO(dir);
  const Courtyard demo(dir);
  const TruthFrame f = demo.frame(0);
  const cv::Mat truth = decode_truth_vsky(demo.read("truth/vsky.png"));
  const cv::Mat ids = demo.read("truth/object_id.png");
  VskyConfig vc;
  vc.directions = 64;
  vc.steps = 24;
  const cv::Mat v = sky_view_factor(f.depth, f.normals, demo.cam(), demo.pose(), vc);
  const cv::Mat static_px = f.occluder == 0;
  const double mae = vsky_mae(v, truth, static_px);
  std::printf("vsky MAE (truth depth, static pixels) %.4f\n", mae);
  for (int id : {1, 2, 3, 4, 5, 6}) {
    const cv::Mat m = (ids == id) & static_px;
    if (cv::countNonZero(m) < 100) continue;
    cv::Mat diff = v - truth;
    std::printf("  object %d: MAE %.4f  bias %+.4f  (%d px)\n", id, vsky_mae(v, truth, m),
                cv::mean(diff, m & (diff == diff))[0], cv::countNonZero(m));
  }
  EXPECT_LE(mae, 0.065);
}

}  // namespace
}  // namespace probeless

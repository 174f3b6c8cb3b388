#include "probeless/eval.hpp"

#include <gtest/gtest.h>

using namespace probeless;
using nlohmann::json;

namespace {

std::vector<json> three_recordings() {
  return {json{{"recording", "a"},
               {"frames", 10},
               {"shadow_recall", 0.9},
               {"sky_color_err_deg", 0.5},
               {"ratio_rel_err_rgb", {0.01, 0.02, 0.30}}},
          json{{"recording", "b"},
               {"frames", 12},
               {"shadow_recall", 0.5},
               {"sky_color_err_deg", 2.5},
               {"ratio_rel_err_rgb", {0.05, 0.01, 0.02}}},
          json{{"recording", "c"},
               {"frames", 14},
               {"shadow_recall", nullptr},
               {"sky_color_err_deg", 1.0},
               {"ratio_rel_err_rgb", nullptr}}};
}

}  // namespace

TEST(EvalSummary, MedianAndWorstFollowTheKeysDirection) {
  const json s = summarize_evaluations(three_recordings());
  const json& recall = s["summary"]["shadow_recall"];
  // Higher is better: the worst is the minimum; the null recording is left out.
  EXPECT_DOUBLE_EQ(recall["worst"].get<double>(), 0.5);
  EXPECT_EQ(recall["worst_is"], "min");
  EXPECT_EQ(recall["recordings"], 2);
  const json& sky = s["summary"]["sky_color_err_deg"];
  EXPECT_DOUBLE_EQ(sky["median"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(sky["worst"].get<double>(), 2.5);
  EXPECT_EQ(sky["worst_is"], "max");
}

TEST(EvalSummary, ArraysAreSummarisedPerChannel) {
  const json s = summarize_evaluations(three_recordings());
  const json& k = s["summary"]["ratio_rel_err_rgb"];
  ASSERT_EQ(k["worst"].size(), 3u);
  EXPECT_DOUBLE_EQ(k["worst"][0].get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(k["worst"][1].get<double>(), 0.02);
  EXPECT_DOUBLE_EQ(k["worst"][2].get<double>(), 0.30);
}

TEST(EvalSummary, DescriptiveKeysAreNotSummarised) {
  const json s = summarize_evaluations(three_recordings());
  EXPECT_FALSE(s["summary"].contains("frames"));
  EXPECT_FALSE(s["summary"].contains("recording"));
  EXPECT_EQ(s["recordings"], json({"a", "b", "c"}));
}

TEST(EvalSummary, TableHasARowPerKeyAndAColumnPerRecording) {
  const auto r = three_recordings();
  const std::string t = evaluation_table_markdown(r, summarize_evaluations(r));
  EXPECT_NE(t.find("| key | a | b | c | median | worst |"), std::string::npos) << t;
  EXPECT_NE(t.find("| shadow_recall | 0.900 | 0.500 | — |"), std::string::npos) << t;
  EXPECT_NE(t.find("| ratio_rel_err_rgb | 0.010 / 0.020 / 0.300 |"), std::string::npos) << t;
}

TEST(EvalSummary, MedianOfAnEvenCountIsTheMeanOfTheMiddleTwo) {
  const std::vector<json> r{json{{"recording", "a"}, {"vsky_mae", 0.1}},
                            json{{"recording", "b"}, {"vsky_mae", 0.3}}};
  EXPECT_DOUBLE_EQ(summarize_evaluations(r)["summary"]["vsky_mae"]["median"].get<double>(), 0.2);
}

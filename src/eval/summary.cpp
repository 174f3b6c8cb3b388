// The summary over several recordings' eval objects, and its Markdown table.
#include "eval/stats.hpp"
#include "probeless/eval.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>

namespace probeless {

namespace {

// Keys that describe a run rather than score it: no summary.
bool is_descriptive(const std::string& key) {
  static const std::set<std::string> kDescriptive = {"recording", "preset", "frames", "estimated_frames",
                                                     "shadow_missed_by_class"};
  return kDescriptive.count(key) > 0;
}

// The worst of a column: its minimum for these, its maximum for the rest.
bool higher_is_better(const std::string& key) {
  static const std::set<std::string> kHigher = {"shadow_precision",      "shadow_recall",
                                                "disparity_density",     "sun_present_accuracy",
                                                "ratio_coverage_2sigma", "sun_confidence_min"};
  return kHigher.count(key) > 0;
}

struct Column {
  std::vector<double> values;  // finite values only
  // The middle value, or the mean of the two middle ones.
  double median() const {
    if (values.empty()) return NAN;
    std::vector<double> v = values;
    std::sort(v.begin(), v.end());
    const std::size_t m = v.size() / 2;
    return v.size() % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
  }
  double worst(bool higher_better) const {
    if (values.empty()) return NAN;
    return higher_better ? *std::min_element(values.begin(), values.end())
                         : *std::max_element(values.begin(), values.end());
  }
};

nlohmann::json summarize_scalar(const Column& col, bool higher_better) {
  return {{"median", number_or_null(col.median())},
          {"worst", number_or_null(col.worst(higher_better))},
          {"recordings", col.values.size()}};
}

// Per channel for arrays (k error R/G/B): each channel its own median and worst.
nlohmann::json summarize_array(const std::vector<Column>& cols, bool higher_better) {
  nlohmann::json median = nlohmann::json::array(), worst = nlohmann::json::array();
  std::size_t n = 0;
  for (const Column& c : cols) {
    median.push_back(number_or_null(c.median()));
    worst.push_back(number_or_null(c.worst(higher_better)));
    n = std::max(n, c.values.size());
  }
  return {{"median", median}, {"worst", worst}, {"recordings", n}};
}

void add_value(const nlohmann::json& v, std::vector<Column>& cols) {
  if (v.is_number()) {
    if (cols.empty()) cols.resize(1);
    const double x = v.get<double>();
    if (std::isfinite(x)) cols[0].values.push_back(x);
  } else if (v.is_array()) {
    if (cols.size() < v.size()) cols.resize(v.size());
    for (std::size_t c = 0; c < v.size(); ++c)
      if (v[c].is_number()) cols[c].values.push_back(v[c].get<double>());
  }
}

std::string format_number(double x) {
  if (!std::isfinite(x)) return "—";
  std::ostringstream os;
  const double a = std::abs(x);
  if (a >= 100)
    os << std::fixed << std::setprecision(1) << x;
  else if (a != 0 && a < 0.001)
    os << std::scientific << std::setprecision(2) << x;
  else
    os << std::fixed << std::setprecision(3) << x;
  return os.str();
}

std::string format_cell(const nlohmann::json& v) {
  if (v.is_number()) return format_number(v.get<double>());
  if (v.is_array()) {
    std::string out;
    for (std::size_t c = 0; c < v.size(); ++c) out += (c ? " / " : "") + format_cell(v[c]);
    return out;
  }
  if (v.is_string()) return v.get<std::string>();
  return "—";
}

}  // namespace

nlohmann::json summarize_evaluations(const std::vector<nlohmann::json>& recordings) {
  std::vector<std::string> keys;  // in the first recording's order
  std::map<std::string, std::vector<Column>> columns;
  std::map<std::string, bool> is_array;
  for (const nlohmann::json& r : recordings)
    for (const auto& [key, value] : r.items()) {
      if (is_descriptive(key)) continue;
      if (!columns.count(key)) keys.push_back(key);
      auto& cols = columns[key];
      if (value.is_array()) is_array[key] = true;
      add_value(value, cols);
    }
  nlohmann::json summary = nlohmann::json::object();
  for (const std::string& key : keys) {
    const bool hb = higher_is_better(key);
    const auto& cols = columns[key];
    if (is_array[key])
      summary[key] = summarize_array(cols, hb);
    else
      summary[key] = cols.empty() ? summarize_scalar(Column{}, hb) : summarize_scalar(cols[0], hb);
    summary[key]["worst_is"] = hb ? "min" : "max";
  }
  nlohmann::json names = nlohmann::json::array();
  for (const nlohmann::json& r : recordings) names.push_back(r.value("recording", std::string()));
  return {{"summary", summary}, {"recordings", names}};
}

std::string evaluation_table_markdown(const std::vector<nlohmann::json>& recordings,
                                      const nlohmann::json& summary) {
  // One row per key, one column per recording, then the median and the worst:
  // the keys are many, the recordings few.
  std::ostringstream os;
  os << "| key |";
  for (const nlohmann::json& r : recordings) os << " " << r.value("recording", std::string("?")) << " |";
  os << " median | worst |\n|---|";
  for (std::size_t i = 0; i < recordings.size() + 2; ++i) os << "---|";
  os << "\n";
  const nlohmann::json& s = summary.at("summary");
  for (const auto& [key, stats] : s.items()) {
    os << "| " << key << " |";
    for (const nlohmann::json& r : recordings)
      os << " " << format_cell(r.value(key, nlohmann::json())) << " |";
    os << " " << format_cell(stats.at("median")) << " | " << format_cell(stats.at("worst")) << " |\n";
  }
  return os.str();
}

}  // namespace probeless

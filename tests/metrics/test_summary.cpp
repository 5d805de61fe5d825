// Sweep summary: quantiles, null-aware statistics, trials.csv round trip.
#include "imacatch/error.hpp"
#include "imacatch/metrics/summary.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

using namespace imacatch::metrics;

TEST(Summary, QuantileType7) {
  EXPECT_FALSE(quantile({}, 0.5).has_value());
  EXPECT_EQ(*quantile({3.0}, 0.95), 3.0);
  EXPECT_EQ(*quantile({4, 1, 3, 2}, 0.5), 2.5);
  // n = 21: p95 at position 19 exactly.
  std::vector<double> v;
  for (int i = 0; i <= 20; ++i) v.push_back(i);
  EXPECT_DOUBLE_EQ(*quantile(v, 0.95), 19.0);
  // n = 10: position 8.55 -> 8 + 0.55 * 1.
  std::vector<double> w;
  for (int i = 0; i < 10; ++i) w.push_back(i);
  EXPECT_NEAR(*quantile(w, 0.95), 8.55, 1e-12);
}

namespace {
std::vector<TrialRecord> records() {
  std::vector<TrialRecord> rs;
  for (int k = 0; k < 5; ++k) {
    TrialMetrics m;
    m.success = k != 2;
    m.safety_lock = k == 2 || k == 4;
    m.lock_reason = k == 2 ? "joint_reflex: joint 5, over" : "cartesian_force";
    m.F_max_N = 7.0 + k + 1.0 / 3.0;
    if (k != 2) m.LOI_Ns = 0.5 + 0.1 * k;  // null for the locked trial
    rs.push_back(TrialRecord::from(k, 100 + k, m, k == 3 ? "bad, accel" : ""));
  }
  return rs;
}
}  // namespace

TEST(Summary, NullAwareCounts) {
  const Summary s = summarize(records());
  EXPECT_EQ(s.trials, 5u);
  EXPECT_EQ(s.successes, 3u);  // k=2 failed, k=3 had a physics error
  EXPECT_DOUBLE_EQ(s.success_rate, 0.6);
  EXPECT_EQ(s.safety_locks, 2u);
  EXPECT_EQ(s.sim_errors, 1u);
  EXPECT_EQ(s.lock_reasons.at("cartesian_force"), 1u);
  const auto loi = std::find_if(s.metrics.begin(), s.metrics.end(), [](const auto& p) { return p.first == "LOI_Ns"; });
  ASSERT_NE(loi, s.metrics.end());
  EXPECT_EQ(loi->second.n, 4u);  // 0.5, 0.6, 0.8, 0.9
  EXPECT_NEAR(*loi->second.median, 0.7, 1e-12);
  EXPECT_NEAR(*loi->second.p95, 0.8 + 0.85 * 0.1, 1e-12);
  const auto dri = std::find_if(s.metrics.begin(), s.metrics.end(), [](const auto& p) { return p.first == "DRI"; });
  EXPECT_EQ(dri->second.n, 0u);
  EXPECT_FALSE(dri->second.median.has_value());
}

TEST(Summary, TrialsCsvRoundTripIsExactAndOrderFree) {
  const auto rs = records();
  std::ostringstream os;
  write_trials_csv(rs, os);
  std::istringstream in(os.str());
  const auto back = read_trials_csv(in, "trials.csv");
  ASSERT_EQ(back.size(), rs.size());
  for (std::size_t i = 0; i < rs.size(); ++i) {
    EXPECT_EQ(back[i].k, rs[i].k);
    EXPECT_EQ(back[i].seed, rs[i].seed);
    EXPECT_EQ(back[i].success, rs[i].success);
    EXPECT_EQ(back[i].values.at("F_max_N"), rs[i].values.at("F_max_N"));  // %.17g: exact
    EXPECT_EQ(back[i].values.at("LOI_Ns").has_value(), rs[i].values.at("LOI_Ns").has_value());
  }
  EXPECT_EQ(back[2].lock_reason, "joint_reflex: joint 5; over");
  EXPECT_EQ(back[3].error, "bad; accel");
  std::ostringstream os2;
  write_trials_csv(back, os2);
  EXPECT_EQ(os2.str(), os.str());
  auto rev = back;
  std::reverse(rev.begin(), rev.end());
  const Summary a = summarize(rs), b = summarize(rev);
  for (std::size_t i = 0; i < a.metrics.size(); ++i) {
    EXPECT_EQ(a.metrics[i].second.median, b.metrics[i].second.median);
    EXPECT_EQ(a.metrics[i].second.p95, b.metrics[i].second.p95);
  }
}

// The margin columns came later: a trials.csv without them reads with nulls; the summary's max is
// the largest non-null value.
TEST(Summary, OlderTrialsCsvWithoutMarginColumnsReads) {
  std::ostringstream os;
  write_trials_csv(records(), os);
  std::string csv = os.str();
  std::vector<std::string> lines;
  std::istringstream ls(csv);
  for (std::string l; std::getline(ls, l);) lines.push_back(l.substr(0, l.rfind(',', l.rfind(',') - 1)));  // drop 2 columns
  std::string old;
  for (const auto& l : lines) old += l + "\n";
  ASSERT_NE(lines[0].find("normal_angle_deg"), std::string::npos);
  ASSERT_EQ(lines[0].find("reflex_ratio_max"), std::string::npos);
  std::istringstream in(old);
  const auto back = read_trials_csv(in, "old.csv");
  ASSERT_EQ(back.size(), 5u);
  EXPECT_FALSE(back[0].values.count("reflex_ratio_max") && back[0].values.at("reflex_ratio_max").has_value());
  const Summary s = summarize(back);
  const auto f = std::find_if(s.metrics.begin(), s.metrics.end(), [](const auto& p) { return p.first == "F_max_N"; });
  EXPECT_DOUBLE_EQ(*f->second.max, 7.0 + 4 + 1.0 / 3.0);
}

TEST(Summary, MalformedTrialsCsvNamesLineAndColumn) {
  std::ostringstream os;
  write_trials_csv(records(), os);
  std::string s = os.str();
  const std::size_t l3 = s.find('\n', s.find('\n') + 1) + 1;  // start of line 3 (k = 1)
  s.replace(l3, 1, "x");
  std::istringstream in(s);
  try {
    read_trials_csv(in, "t.csv");
    FAIL();
  } catch (const imacatch::FileError& e) {
    EXPECT_EQ(std::string(e.what()), "t.csv:3: column 'k': malformed value 'x'");
    EXPECT_EQ(e.site().position, 3u);
    EXPECT_TRUE(e.is_line());
    EXPECT_EQ(e.site().field, "column 'k'");
  }
}

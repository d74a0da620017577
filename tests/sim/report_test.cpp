// The sim's result handling: statistics, the summary, its JSON and text, and the files written
// (trajectory CSV, plots, annotated video), each read back.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "support/test_support.hpp"
#include "vtolpilot/core/csv.hpp"
#include "vtolpilot/sim/plots.hpp"
#include "vtolpilot/sim/report.hpp"
#include "vtolpilot/sim/video.hpp"

namespace vtol {
namespace {

// A strict JSON syntax check (RFC 8259 grammar, no semantics): true when text is one value.
class JsonChecker {
 public:
  explicit JsonChecker(const std::string& text) : s_(text) {}
  bool valid() {
    ws();
    if (!value()) return false;
    ws();
    return i_ == s_.size();
  }

 private:
  bool value() {
    if (i_ >= s_.size()) return false;
    const char c = s_[i_];
    if (c == '{') return container('}', true);
    if (c == '[') return container(']', false);
    if (c == '"') return string();
    for (const char* word : {"true", "false", "null"}) {
      if (s_.compare(i_, std::strlen(word), word) == 0) {
        i_ += std::strlen(word);
        return true;
      }
    }
    return number();
  }
  bool container(char close, bool object) {
    ++i_;
    ws();
    if (peek(close)) return ++i_, true;
    while (true) {
      ws();
      if (object) {
        if (!string()) return false;
        ws();
        if (!peek(':')) return false;
        ++i_;
        ws();
      }
      if (!value()) return false;
      ws();
      if (peek(close)) return ++i_, true;
      if (!peek(',')) return false;
      ++i_;
    }
  }
  bool string() {
    if (!peek('"')) return false;
    for (++i_; i_ < s_.size(); ++i_) {
      const char c = s_[i_];
      if (c == '"') return ++i_, true;
      if (static_cast<unsigned char>(c) < 0x20) return false;
      if (c == '\\') ++i_;
    }
    return false;
  }
  bool number() {
    const std::size_t start = i_;
    if (peek('-')) ++i_;
    if (!digits()) return false;
    if (peek('.')) {
      ++i_;
      if (!digits()) return false;
    }
    if (peek('e') || peek('E')) {
      ++i_;
      if (peek('+') || peek('-')) ++i_;
      if (!digits()) return false;
    }
    return i_ > start;
  }
  bool digits() {
    const std::size_t start = i_;
    while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
    return i_ > start;
  }
  bool peek(char c) const { return i_ < s_.size() && s_[i_] == c; }
  void ws() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  const std::string& s_;
  std::size_t i_ = 0;
};

bool is_valid_json(const std::string& text) {
  return JsonChecker(text).valid();
}

RunResult run_with(RunOutcome outcome, std::optional<double> error_m, double max_tilt_deg,
                   int retries) {
  RunResult r;
  r.scenario = "landing";
  r.outcome = outcome;
  r.expected = ExpectedOutcome::kSafe;
  r.as_expected = meets(outcome, r.expected);
  r.touchdown_error_m = error_m;
  r.max_tilt_deg = max_tilt_deg;
  r.max_roll_deg = max_tilt_deg;
  r.max_pitch_deg = 0.5 * max_tilt_deg;
  r.retries = retries;
  r.time_to_land_s = 40.0;
  r.sim_time_s = 50.0;
  r.wall_time_s = 5.0;
  return r;
}

// A straight descent from (north, east, height) start to end over duration_s at 30 Hz.
std::vector<TrajectorySample> straight_line(const Eigen::Vector3d& start_neh,
                                            const Eigen::Vector3d& end_neh, double duration_s) {
  std::vector<TrajectorySample> out;
  const int n = static_cast<int>(duration_s * 30);
  for (int i = 0; i <= n; ++i) {
    const double a = static_cast<double>(i) / n;
    const Eigen::Vector3d neh = (1 - a) * start_neh + a * end_neh;
    TrajectorySample s;
    s.t_s = i / 30.0;
    s.p_ned_m = Eigen::Vector3d(neh.x(), neh.y(), -neh.z());
    s.height_m = neh.z();
    s.state = a < 0.5 ? "search" : "descend";
    out.push_back(s);
  }
  return out;
}

int non_white_pixels(const cv::Mat& bgr) {
  int count = 0;
  for (int v = 0; v < bgr.rows; ++v) {
    for (int u = 0; u < bgr.cols; ++u) {
      if (bgr.at<cv::Vec3b>(v, u) != cv::Vec3b(255, 255, 255)) ++count;
    }
  }
  return count;
}

bool is_red(const cv::Vec3b& px) {
  return px[2] > 150 && px[1] < 90 && px[0] < 90;
}

TEST(Stats, NearestRankPercentileOfHandComputedSets) {
  // GIVEN 1..20 in a scrambled order: ceil(0.95·20) = 19 → the 19th smallest
  std::vector<double> twenty;
  for (int i = 0; i < 20; ++i) twenty.push_back((i * 7) % 20 + 1);
  const Stats s20 = stats_of(twenty);
  EXPECT_EQ(s20.n, 20u);
  EXPECT_DOUBLE_EQ(s20.mean, 10.5);
  EXPECT_DOUBLE_EQ(s20.p95, 19.0);
  EXPECT_DOUBLE_EQ(s20.max, 20.0);
  // AND three values: ceil(2.85) = 3 → the largest; 21 values: ceil(19.95) = 20 → the 20th
  const Stats s3 = stats_of({0.3, 0.1, 0.2});
  EXPECT_DOUBLE_EQ(s3.p95, 0.3);
  EXPECT_NEAR(s3.mean, 0.2, 1e-12);
  std::vector<double> twenty_one = twenty;
  twenty_one.push_back(21);
  EXPECT_DOUBLE_EQ(stats_of(twenty_one).p95, 20.0);
  // AND 100 values 1..100: exactly rank 95 (no floating-point round-up to 96)
  std::vector<double> hundred;
  for (int i = 100; i >= 1; --i) hundred.push_back(i);
  EXPECT_DOUBLE_EQ(stats_of(hundred).p95, 95.0);
  // AND one value is its own p95; an empty set is all zero
  EXPECT_DOUBLE_EQ(stats_of({0.07}).p95, 0.07);
  const Stats empty = stats_of({});
  EXPECT_EQ(empty.n, 0u);
  EXPECT_EQ(empty.mean, 0.0);
  EXPECT_EQ(empty.p95, 0.0);
  EXPECT_EQ(empty.max, 0.0);
}

TEST(Summary, CountsOutcomesAndAggregatesOnlyLandedErrors) {
  // GIVEN three landings, a safe abort and an unsafe run that both carry bogus errors
  std::vector<RunResult> runs = {
      run_with(RunOutcome::kLanded, 0.10, 4.0, 0),
      run_with(RunOutcome::kLanded, 0.30, 6.0, 1),
      run_with(RunOutcome::kLanded, 0.20, 5.0, 0),
      run_with(RunOutcome::kAbortedSafely, 3.0, 3.0, 3),
      run_with(RunOutcome::kUnsafe, 5.0, 12.5, 0),
  };
  runs[2].wall_time_s = 15.0;  // total 250 s simulated in 35 s wall
  runs[3].time_to_land_s.reset();
  // WHEN summarised
  const SimSummary s = summarise("landing", 1234, runs);
  // THEN each outcome is counted
  EXPECT_EQ(s.runs, 5);
  EXPECT_EQ(s.landed, 3);
  EXPECT_EQ(s.reached, 0);
  EXPECT_EQ(s.aborted_safely, 1);
  EXPECT_EQ(s.unsafe, 1);
  // AND the error and time statistics are over the three landings only
  EXPECT_EQ(s.touchdown_error_m.n, 3u);
  EXPECT_NEAR(s.touchdown_error_m.mean, 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(s.touchdown_error_m.max, 0.3);
  EXPECT_EQ(s.time_to_land_s.n, 3u);
  EXPECT_EQ(s.final_drift_m.n, 0u);
  // AND the attitude maxima and retries are over every run, the unsafe one included
  EXPECT_DOUBLE_EQ(s.max_tilt_deg, 12.5);
  EXPECT_DOUBLE_EQ(s.max_roll_deg, 12.5);
  EXPECT_DOUBLE_EQ(s.max_pitch_deg, 6.25);
  EXPECT_EQ(s.retries_total, 4);
  EXPECT_EQ(s.retries_max, 3);
  EXPECT_NEAR(s.real_time_factor, 250.0 / 35.0, 1e-12);
}

TEST(Summary, TakeOffCountsReachedAndDrift) {
  RunResult a = run_with(RunOutcome::kReached, std::nullopt, 3.0, 0);
  a.final_drift_m = 0.4;
  RunResult b = run_with(RunOutcome::kReached, std::nullopt, 2.0, 0);
  b.final_drift_m = 0.2;
  const SimSummary s = summarise("takeoff", 7, {a, b});
  EXPECT_EQ(s.reached, 2);
  EXPECT_EQ(s.landed, 0);
  EXPECT_EQ(s.touchdown_error_m.n, 0u);
  EXPECT_EQ(s.final_drift_m.n, 2u);
  EXPECT_DOUBLE_EQ(s.final_drift_m.p95, 0.4);
  EXPECT_EQ(s.time_to_land_s.n, 2u);
}

TEST(Summary, SaysWhereTheWallTimeWentPerSimulatedSecond) {
  // GIVEN two runs of 10 s simulated each, their wall time split by stage
  RunResult a = run_with(RunOutcome::kLanded, 0.05, 3.0, 0);
  RunResult b = run_with(RunOutcome::kLanded, 0.05, 3.0, 0);
  a.sim_time_s = b.sim_time_s = 10.0;
  a.wall = {0.1, 0.4, 0.6, 0.0, 0.02};
  b.wall = {0.1, 0.4, 0.6, 0.2, 0.02};
  // WHEN summarised
  const SimSummary s = summarise("landing", 1, {a, b});
  // THEN the split is summed, printed per simulated second and carried in the JSON
  EXPECT_NEAR(s.wall.vision_s, 1.2, 1e-12);
  EXPECT_NEAR(s.wall.record_s, 0.2, 1e-12);
  EXPECT_NE(summary_text(s).find(
                "wall ms per simulated s: setup 10, camera 40, vision 60, record 10, rest 2"),
            std::string::npos)
      << summary_text(s);
  const std::string json = to_json(s).str();
  EXPECT_NE(json.find("\"wall_s\":{\"setup\":0.2,\"camera\":0.8,\"vision\":1.2,"),
            std::string::npos)
      << json;
}

TEST(SummaryJson, HasTheKeysAndParses) {
  // GIVEN a summary with landings
  const SimSummary s = summarise("landing \"windy\"", 1234,
                                 {run_with(RunOutcome::kLanded, 0.06, 6.1, 0),
                                  run_with(RunOutcome::kUnsafe, std::nullopt, 12.0, 2)});
  const std::string json = to_json(s).str();
  // THEN it is valid JSON with every key and the landing statistics as numbers
  EXPECT_TRUE(is_valid_json(json)) << json;
  for (const char* key :
       {"\"scenario\":\"landing \\\"windy\\\"\"", "\"seed\":1234", "\"runs\":2", "\"landed\":1",
        "\"reached\":0", "\"aborted_safely\":0", "\"unsafe\":1",
        "\"touchdown_error_m\":{\"n\":1,\"mean\":0.06,\"p95\":0.06,\"max\":0.06}",
        "\"final_drift_m\":{\"n\":0,\"mean\":null,\"p95\":null,\"max\":null}",
        "\"time_to_land_s\":{\"n\":1,\"mean\":40,", "\"max_roll_deg\":12", "\"max_pitch_deg\":6",
        "\"max_tilt_deg\":12", "\"retries\":2", "\"retries_max\":2", "\"real_time_factor\":10"}) {
    EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
  }
  // AND without any landing (or wall time) the statistics are null, still valid JSON
  RunResult aborted = run_with(RunOutcome::kAbortedSafely, std::nullopt, 1.0, 0);
  aborted.wall_time_s = 0;
  const std::string none = to_json(summarise("landing", 1, {aborted})).str();
  EXPECT_TRUE(is_valid_json(none)) << none;
  EXPECT_NE(none.find("\"touchdown_error_m\":{\"n\":0,\"mean\":null"), std::string::npos);
  EXPECT_NE(none.find("\"real_time_factor\":null"), std::string::npos);
}

TEST(RunJson, OneRunWithoutTrajectoryParses) {
  RunResult r = run_with(RunOutcome::kLanded, 0.07, 6.1, 1);
  r.index = 4;
  r.seed = 18446744073709551615ull;  // the whole uint64 range survives
  r.reason = "touchdown 0.07 m from the pad";
  r.pad_ne_m = Eigen::Vector2d(1.5, -2);
  r.trajectory = straight_line({0, 0, 5}, {0, 0, 0}, 1.0);
  r.max_tilt_t_s = 12.5;
  r.max_tilt_state = "ascend";
  r.max_tilt_height_m = 0.25;
  const std::string json = to_json(r).str();
  EXPECT_TRUE(is_valid_json(json)) << json;
  for (const char* key :
       {"\"index\":4", "\"seed\":18446744073709551615", "\"outcome\":\"landed\"",
        "\"touchdown_error_m\":0.07", "\"final_drift_m\":null", "\"pad_ne_m\":[1.5,-2]",
        "\"samples\":31", "\"retries\":1", "\"max_tilt_t_s\":12.5", "\"max_tilt_state\":\"ascend\"",
        "\"max_tilt_height_m\":0.25"}) {
    EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
  }
}

TEST(Judge, EachExpectedOutcomeTakesItsOutcomesAndNeverAnUnsafeOne) {
  // GIVEN every outcome against every expectation
  using E = ExpectedOutcome;
  using O = RunOutcome;
  // THEN success takes a landing or a reach, abort a safe abort, safe any of the three
  EXPECT_TRUE(meets(O::kLanded, E::kSuccess));
  EXPECT_TRUE(meets(O::kReached, E::kSuccess));
  EXPECT_FALSE(meets(O::kAbortedSafely, E::kSuccess));
  EXPECT_TRUE(meets(O::kAbortedSafely, E::kAbort));
  EXPECT_FALSE(meets(O::kLanded, E::kAbort));
  EXPECT_FALSE(meets(O::kReached, E::kAbort));
  for (O o : {O::kLanded, O::kReached, O::kAbortedSafely}) EXPECT_TRUE(meets(o, E::kSafe));
  // AND unsafe meets none
  for (E e : {E::kSuccess, E::kAbort, E::kSafe}) EXPECT_FALSE(meets(O::kUnsafe, e));
}

TEST(Judge, ARunNotAsItsScenarioExpectsIsSaidAndCounted) {
  // GIVEN a landing scenario's two runs: one landed, one aborted safely
  RunResult landed = run_with(RunOutcome::kLanded, 0.06, 3.0, 0);
  RunResult aborted = run_with(RunOutcome::kAbortedSafely, std::nullopt, 2.0, 0);
  aborted.index = 1;
  for (RunResult* r : {&landed, &aborted}) {
    r->expected = ExpectedOutcome::kSuccess;
    r->as_expected = meets(r->outcome, r->expected);
  }
  aborted.reason = "aborted (standby)";
  // WHEN summarised THEN the abort is the one not as expected, in its line, the text and the JSON
  EXPECT_EQ(progress_line(aborted, 2),
            "run 2/2 seed 0: aborted safely (aborted (standby)), max tilt 2.0°, 0 retries, NOT AS "
            "EXPECTED (success)");
  EXPECT_EQ(progress_line(landed, 2).find("EXPECTED"), std::string::npos);
  const SimSummary s = summarise("landing", 1, {landed, aborted});
  EXPECT_EQ(s.unexpected, 1);
  EXPECT_EQ(s.unsafe, 0);
  EXPECT_NE(summary_text(s).find("expected success, 1 not as expected"), std::string::npos)
      << summary_text(s);
  const std::string json = to_json(s).str();
  EXPECT_NE(json.find("\"expected\":\"success\",\"unexpected\":1"), std::string::npos) << json;
  EXPECT_NE(to_json(aborted).str().find("\"expected\":\"success\",\"as_expected\":false"),
            std::string::npos);
}

TEST(ProgressLine, ReadsLikeTheIssue) {
  RunResult r = run_with(RunOutcome::kLanded, 0.06, 6.1, 0);
  r.index = 2;
  r.seed = 1234;
  r.time_to_land_s = 41.2;
  EXPECT_EQ(progress_line(r, 100),
            "run 3/100 seed 1234: landed 0.06 m in 41.2 s, max tilt 6.1°, 0 retries");
  RunResult bad = run_with(RunOutcome::kUnsafe, std::nullopt, 12.3, 1);
  bad.reason = "tilt 12.3° > 10°";
  EXPECT_EQ(progress_line(bad, 5),
            "run 1/5 seed 0: UNSAFE (tilt 12.3° > 10°), max tilt 12.3°, 1 retry");
  const std::string text = summary_text(summarise("landing", 9, {r, bad}));
  EXPECT_NE(text.find("1 landed, 0 aborted safely, 1 unsafe"), std::string::npos) << text;
  EXPECT_NE(text.find("touchdown error: mean 0.060"), std::string::npos) << text;
}

TEST(TrajectoryCsv, RoundTripsThroughTheCsvReader) {
  // GIVEN a run of 31 samples, some with an estimate and a setpoint, one state with a comma
  test::TempDir dir;
  RunResult r;
  r.trajectory = straight_line({1, 2, 5}, {1, 2, 0}, 1.0);
  r.trajectory[10].roll_rad = 0.1;
  r.trajectory[10].height_est_m = 3.25;
  r.trajectory[10].setpoint_ned_m = Eigen::Vector3d(0.5, -0.5, -3);
  r.trajectory[11].state = "odd,name";
  r.trajectory[10].t_loop_us = 10'333'333;
  r.trajectory[10].rel_est_ne_m = Eigen::Vector2d(0.25, -0.5);
  r.pad_ne_m = Eigen::Vector2d(1.5, -2.0);
  r.trajectory[12].height_source = "vision";
  r.trajectory[12].terrain_height_m = 2.875;
  r.trajectory[12].height_target_m = 3.0;
  // WHEN written and read back
  const std::string path = dir.file("run_000.csv");
  ASSERT_TRUE(write_trajectory_csv(path, r));
  const Expected<std::string> text = csv::read_file(path);
  ASSERT_TRUE(text);
  csv::LineReader reader(*text, path);
  ASSERT_TRUE(reader.read_header(kTrajectoryCsvHeader));
  std::vector<std::vector<std::string>> rows;
  while (const auto row = reader.next_row()) {
    std::vector<std::string> fields;
    for (const std::string_view f : csv::split(*row)) fields.emplace_back(f);
    rows.push_back(fields);
  }
  // THEN there is one row per sample with every column, the values in their units
  ASSERT_EQ(rows.size(), 31u);
  EXPECT_EQ(rows[0].size(), 28u);
  EXPECT_EQ(rows[30][0], "1");                                 // t_s
  EXPECT_DOUBLE_EQ(std::stod(rows[10][7]), 0.1 * 180 / M_PI);  // roll_deg
  EXPECT_EQ(rows[10][11], "3.25");                             // height_est_m
  EXPECT_EQ(rows[9][11], "");                                  // no estimate
  EXPECT_EQ(rows[10][16], "-3");                               // sp_down_m
  EXPECT_EQ(rows[10][20], "10333333");                         // t_loop_us
  EXPECT_EQ(rows[0][21], "1.5");                               // pad_north_m
  EXPECT_EQ(rows[10][24], "-0.5");                             // rel_est_east_m
  EXPECT_EQ(rows[9][23], "");                                  // no pad estimate
  EXPECT_EQ(rows[12][25], "vision");                           // height_source
  EXPECT_EQ(rows[12][26], "2.875");                            // terrain_est_m
  EXPECT_EQ(rows[12][27], "3");                                // height_target_m
  EXPECT_EQ(rows[11][26], "");                                 // not following
  EXPECT_EQ(rows[10][12], "search");
  EXPECT_EQ(rows[20][12], "descend");
  EXPECT_NE(text->find(",\"odd,name\",0,"), std::string::npos);  // quoted, then pad_seen
  EXPECT_DOUBLE_EQ(std::stod(rows[15][10]), r.trajectory[15].height_m);
}

TEST(Plots, WritesThreeImagesWithThePadWhereItIs) {
  // GIVEN one landing whose pad lies 3 m north, 2 m west, flown in well south-east of it
  test::TempDir dir;
  RunResult r = run_with(RunOutcome::kLanded, 0.1, 5.0, 0);
  r.pad_ne_m = Eigen::Vector2d(3, -2);
  r.trajectory = straight_line({-3, 2, 6}, {-3, 3, 0}, 2.0);
  RunResult aborted = run_with(RunOutcome::kAbortedSafely, std::nullopt, 2.0, 0);
  aborted.pad_ne_m = r.pad_ne_m;
  aborted.trajectory = straight_line({-2, 2, 6}, {-2, 2.5, 6}, 1.0);
  const std::vector<RunResult> runs = {r, aborted};
  // WHEN plotted
  ASSERT_TRUE(write_plots(dir.path() + "/plots", runs, 0.75));
  // THEN the three images re-read at their sizes and have content
  const cv::Mat top = cv::imread(dir.path() + "/plots/top_view.png");
  const cv::Mat height = cv::imread(dir.path() + "/plots/height.png");
  const cv::Mat hist = cv::imread(dir.path() + "/plots/error_hist.png");
  ASSERT_EQ(top.size(), cv::Size(kTopViewWidthPx, kTopViewHeightPx));
  ASSERT_EQ(height.size(), cv::Size(kHeightPlotWidthPx, kHeightPlotHeightPx));
  ASSERT_EQ(hist.size(), cv::Size(kHistogramWidthPx, kHistogramHeightPx));
  for (const cv::Mat* img : {&top, &height, &hist}) {
    EXPECT_GT(non_white_pixels(*img), img->total() / 100);
  }
  // AND the top view is north up, east right: the pad's red centroid (in the plot area) is
  // above and left of the trajectories' ends, at the metre scale of the axes
  const PlotAxes axes = top_view_axes(runs, 0.75);
  const double px_per_m = axes.area_px.width / (axes.x_max - axes.x_min);
  EXPECT_NEAR(px_per_m, axes.area_px.height / (axes.y_max - axes.y_min), 1e-9);
  double sum_u = 0, sum_v = 0, red = 0;
  for (int v = axes.area_px.y; v < axes.area_px.br().y; ++v) {
    for (int u = axes.area_px.x; u < axes.area_px.br().x; ++u) {
      if (!is_red(top.at<cv::Vec3b>(v, u))) continue;
      sum_u += u;
      sum_v += v;
      ++red;
    }
  }
  ASSERT_GT(red, 0);
  const cv::Point2d pad_px(sum_u / red, sum_v / red);
  const cv::Point2d expected = axes.to_px(-2, 3);  // (east, north)
  EXPECT_NEAR(pad_px.x, expected.x, 1.5);
  EXPECT_NEAR(pad_px.y, expected.y, 1.5);
  EXPECT_NEAR(red, M_PI * std::pow(0.75 * px_per_m, 2), 0.05 * red);  // the disc's area
  const cv::Point2d end_px = axes.to_px(3, -3);    // the landing's end (east 3, north -3)
  EXPECT_GT(end_px.y - pad_px.y, 5.9 * px_per_m);  // 6 m south → lower in the image
  EXPECT_GT(end_px.x - pad_px.x, 4.9 * px_per_m);  // 5 m east → to the right
  const cv::Vec3b at_end = top.at<cv::Vec3b>(cv::Point(end_px));
  EXPECT_NE(at_end, cv::Vec3b(255, 255, 255));  // the landing's end marker is drawn there
}

TEST(Plots, ATerrainFollowingRunGetsItsProfileAndMapDrawnWhereTheyAre) {
  // GIVEN a follow run 20 m north at 3 m over a 1 m bump (ground up 1 m from 8 to 12 m), on
  // vision then the laser, with map points on the bump; and a landing run before it
  RunResult landing = run_with(RunOutcome::kLanded, 0.1, 5.0, 0);
  landing.trajectory = straight_line({0, 0, 5}, {0, 0, 0}, 2.0);
  RunResult r = run_with(RunOutcome::kReached, std::nullopt, 4.0, 0);
  r.index = 1;
  const auto ground = [](double north) { return north >= 8 && north <= 12 ? 1.0 : 0.0; };
  for (int i = 0; i <= 300; ++i) {
    TrajectorySample s;
    s.t_s = i / 15.0;
    const double north = 20.0 * i / 300;
    s.height_m = 3.0;
    s.p_ned_m = Eigen::Vector3d(north, 0, -(ground(north) + 3.0));
    s.state = "follow";
    s.height_source = i < 150 ? "vision" : "laser";
    s.terrain_height_m = 3.0;
    s.height_target_m = 3.0;
    s.setpoint_ned_m = s.p_ned_m;
    r.trajectory.push_back(s);
  }
  for (int k = 0; k < 40; ++k) r.terrain_map_ned_m.emplace_back(8 + 0.1 * k, 0.2, -1.0);
  test::TempDir dir;
  // WHEN plotted
  ASSERT_TRUE(write_plots(dir.path(), {landing, r}, 0.75));
  // THEN both terrain plots are written at their sizes
  const cv::Mat profile = cv::imread(dir.file("terrain_profile.png"));
  const cv::Mat map = cv::imread(dir.file("terrain_map.png"));
  ASSERT_EQ(profile.size(), cv::Size(kProfilePlotWidthPx, kProfilePlotHeightPx));
  ASSERT_EQ(map.size(), cv::Size(kTopViewWidthPx, kTopViewHeightPx));
  // AND the source strip under the profile turns from vision green to laser blue half-way
  int green_u = -1, blue_u = -1;
  for (int v = 0; v < profile.rows; ++v) {
    for (int u = 0; u < 830; ++u) {  // left of the legend
      const cv::Vec3b c = profile.at<cv::Vec3b>(v, u);
      if (c == cv::Vec3b(0, 160, 0) && v > 480) green_u = std::max(green_u, u);
      if (c == cv::Vec3b(255, 120, 0) && v > 480 && blue_u < 0) blue_u = u;
    }
  }
  ASSERT_GT(green_u, 0);
  ASSERT_GT(blue_u, 0);
  EXPECT_NEAR(0.5 * (green_u + blue_u), 70 + 760 / 2, 6);
  EXPECT_GT(non_white_pixels(map), map.total() / 200);
}

TEST(Plots, NoTerrainPlotsWithoutAFollowRun) {
  test::TempDir dir;
  RunResult landing = run_with(RunOutcome::kLanded, 0.1, 5.0, 0);
  landing.trajectory = straight_line({0, 0, 5}, {0, 0, 0}, 2.0);
  ASSERT_TRUE(write_plots(dir.path(), {landing}, 0.75));
  EXPECT_TRUE(cv::imread(dir.file("terrain_profile.png")).empty());
  EXPECT_TRUE(cv::imread(dir.file("terrain_map.png")).empty());
}

TEST(Plots, EmptyRunSetStillWritesLabelledPlots) {
  test::TempDir dir;
  ASSERT_TRUE(write_plots(dir.path(), {}, 0.75));
  for (const char* name : {"top_view.png", "height.png", "error_hist.png"}) {
    const cv::Mat img = cv::imread(dir.file(name));
    ASSERT_FALSE(img.empty()) << name;
    EXPECT_GT(non_white_pixels(img), 0) << name;  // axes and title
  }
}

TEST(AnnotatedVideo, WritesFramesThatReadBack) {
  // GIVEN 9 grey camera frames with overlays, the pad seen from the 5th on
  test::TempDir dir;
  const std::string path = dir.file("run.avi");
  AnnotatedVideo video;
  ASSERT_TRUE(video.open(path, cv::Size(640, 480), 30.0));
  const cv::Mat camera(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  constexpr int kFrames = 9;
  for (int i = 0; i < kFrames; ++i) {
    AnnotatedVideo::Overlay o;
    o.t_s = i / 30.0;
    o.state = "descend";
    o.height_m = 3.0 - 0.1 * i;
    if (i >= 4) {
      o.pad_px = cv::Point2d(400, 300);
      o.pad_radius_px = 40;
    }
    ASSERT_TRUE(video.add(camera, o));
  }
  // AND a frame of the wrong size is refused
  EXPECT_FALSE(video.add(cv::Mat(240, 320, CV_8UC3), AnnotatedVideo::Overlay{}));
  ASSERT_TRUE(video.close());
  EXPECT_EQ(video.frames_written(), kFrames);
  // WHEN read back
  cv::VideoCapture capture(path);
  ASSERT_TRUE(capture.isOpened());
  std::vector<cv::Mat> frames;
  for (cv::Mat f; capture.read(f);) frames.push_back(f.clone());
  // THEN every frame is there at its size, the text band darkened and the pad circle drawn
  ASSERT_EQ(static_cast<int>(frames.size()), kFrames);
  EXPECT_EQ(frames[0].size(), cv::Size(640, 480));
  const cv::Scalar band = cv::mean(frames[0](cv::Rect(10, 0, 280, 6)));
  EXPECT_LT(band[1], 80);  // 0.4 × 128 ≈ 51 + MJPEG
  const cv::Vec3b rim_before = frames[3].at<cv::Vec3b>(300, 440);
  const cv::Vec3b rim_after = frames[4].at<cv::Vec3b>(300, 440);  // on the circle, r = 40
  EXPECT_LT(std::abs(rim_before[1] - 128), 20);
  EXPECT_GT(rim_after[1], 200);
  EXPECT_LT(rim_after[2], 90);
}

TEST(Plots, AnEqualScaleMapFitsATallBoxIntoAWideArea) {
  // GIVEN a box 10 m north by 2 m east and a plot area twice as wide as it is tall
  const Eigen::Vector2d lo(-5, 1), hi(5, 3);
  const cv::Rect area(10, 20, 800, 400);
  // WHEN mapped
  const PlotAxes axes = equal_scale_ne_axes(lo, hi, area);
  // THEN a metre has as many pixels east as north
  const double px_per_m_east = area.width / (axes.x_max - axes.x_min);
  EXPECT_NEAR(px_per_m_east, area.height / (axes.y_max - axes.y_min), 1e-9);
  // AND the box's corners are inside the area with the north span (the tight one) filling 91 %
  for (const Eigen::Vector2d& c : {lo, hi}) {
    const cv::Point2d p = axes.to_px(c.y(), c.x());
    EXPECT_TRUE(p.x > area.x && p.x < area.br().x && p.y > area.y && p.y < area.br().y);
  }
  EXPECT_NEAR((axes.to_px(2, -5) - axes.to_px(2, 5)).y, area.height / 1.1, 1e-6);
  // AND it is centred on the box
  const cv::Point2d centre = axes.to_px(2, 0);
  EXPECT_NEAR(centre.x, area.x + area.width / 2.0, 1e-9);
  EXPECT_NEAR(centre.y, area.y + area.height / 2.0, 1e-9);
}

}  // namespace
}  // namespace vtol

// stream_sweep (the streaming `screwprop sweep`) against run_sweep and sweep_csv: same points, same bytes,
// same counts, whatever the number of threads.
#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <fmt/format.h>

#include "screwprop/config/problem_file.hpp"
#include "screwprop/study/design_points.hpp"
#include "screwprop/study/sweep.hpp"

namespace screwprop {
namespace {

const std::string kProblem = std::string(SCREWPROP_SOURCE_DIR) + "/problems/paper_maarco.yaml";

// A streamed sweep's counts against those of the vector sweep's points.
void expect_same_counts(const SweepSummary& sum, const SweepSummary& counted) {
  EXPECT_EQ(sum.points, counted.points);
  EXPECT_EQ(sum.ok, counted.ok);
  EXPECT_EQ(sum.infeasible, counted.infeasible);
  EXPECT_EQ(sum.unbounded, counted.unbounded);
  EXPECT_EQ(sum.invalid, counted.invalid);
  EXPECT_EQ(sum.buried, counted.buried);
  EXPECT_EQ(sum.immobile, counted.immobile);
  EXPECT_EQ(sum.best_max_payload, counted.best_max_payload);
}

TEST(StreamSweep, RowsCountsAndBytesMatchTheVectorSweep) {
  // blade_tip: part of the grid leaves the domain, so invalid rows with messages are in the file too.
  const Problem p = load_problem(kProblem, {"model.sinkage_reference=blade_tip"});
  // More points than one chunk, not a multiple of it: the slices and their seams are exercised.
  const SweepAxis x = parse_axis("drive.ballast_diameter=0.5x:3x:97", p.vehicle, "--x");
  const SweepAxis y = parse_axis("drive.blade_height=0.2x:3x:91", p.vehicle, "--y");
  ASSERT_GT(x.values.size() * y.values.size(), 2 * kDesignChunk);
  for (const Substrate& sub : p.substrates) {
    const auto points = run_sweep(p.vehicle, sub, x, y);
    const std::string expected = sweep_csv(x, y, points);
    SweepSummary counted;
    for (const auto& pt : points) counted.add(pt);
    EXPECT_GT(counted.ok, 0u);
    EXPECT_GT(counted.invalid, 0u);
    for (int threads : {1, 2, 3}) {
      std::string csv = sweep_csv_header(x, y);
      std::size_t rows = 0;
      const SweepSummary sum = stream_sweep(
          p.vehicle, sub, x, y,
          [&](const SweepPoint& pt) {
            ASSERT_LT(rows, points.size());
            EXPECT_EQ(pt.x, points[rows].x);
            EXPECT_EQ(pt.y, points[rows].y);
            ++rows;
            append_sweep_csv_row(csv, x, y, pt);
          },
          threads);
      EXPECT_EQ(rows, points.size());
      EXPECT_EQ(csv, expected) << sub.name << " with " << threads << " threads";
      EXPECT_EQ(sum.points, points.size());
      expect_same_counts(sum, counted);
    }
  }
}

// stream_sweep_csv (what `screwprop sweep` writes) against sweep_csv of the vector sweep: the same bytes in
// buffers, the same counts, with and without the tier (whose rows take the SweepPoint path), any threads.
TEST(StreamSweepCsv, BytesAndCountsMatchTheVectorSweep) {
  for (const char* tier : {"model.bearing_check=off", "model.bearing_check=on"}) {
    const Problem p = load_problem(kProblem, {"model.sinkage_reference=blade_tip", tier});
    const bool tier_columns = tier_on(p.vehicle);
    EXPECT_EQ(tier_columns, std::string(tier).ends_with("on"));
    // a 2-D grid, and a 1-D sweep (no y axis) of more points than one thread's slice
    for (const bool one_d : {false, true}) {
      const SweepAxis x = parse_axis(one_d ? "drive.blade_height=0.2x:3x:4500" : "drive.ballast_diameter=0.5x:3x:97",
                                     p.vehicle, "--x");
      const SweepAxis y = one_d ? SweepAxis{} : parse_axis("drive.blade_height=0.2x:3x:91", p.vehicle, "--y");
      for (const Substrate& sub : p.substrates) {
        const auto points = run_sweep(p.vehicle, sub, x, y);
        std::string expected = sweep_csv(x, y, points, tier_columns);
        expected.erase(0, sweep_csv_header(x, y, tier_columns).size());
        SweepSummary counted;
        for (const auto& pt : points) counted.add(pt);
        EXPECT_GT(counted.invalid, 0u);
        for (int threads : {1, 2, 3}) {
          std::string csv;
          std::size_t writes = 0;
          const SweepSummary sum = stream_sweep_csv(
              p.vehicle, sub, x, y,
              [&](std::string_view rows) {
                ++writes;
                csv += rows;
              },
              threads);
          EXPECT_EQ(csv, expected) << sub.name << ", " << tier << ", " << threads << " threads";
          EXPECT_GE(writes, 1u);
          EXPECT_EQ(sum.points, points.size());
          expect_same_counts(sum, counted);
        }
      }
    }
  }
}

// The sweep writer formats m* and U with std::to_chars(general, 17) where append_sweep_csv_row uses fmt's
// {:.17g}: the two give the same characters, over every magnitude, the exponent form's switch points
// (1e-5, 1e17), subnormals, zeros, infinities and NaN.
TEST(StreamSweepCsv, ToCharsGivesFmtsSeventeenDigits) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mantissa(1.0, 10.0);
  std::uniform_int_distribution<int> exponent(-320, 308);
  std::vector<double> values{0.0, -0.0, 1.0, 1e-5, 9.9999999999999991e-6, 1e17, 9.9999999999999984e16, 1e16,
                             0.1, 5e-324, std::numeric_limits<double>::max(), std::numeric_limits<double>::min(),
                             std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                             std::nan("")};
  for (int k = 0; k < 100000; ++k) {
    const double v = mantissa(rng) * std::pow(10.0, exponent(rng));
    values.push_back(k % 2 ? v : -v);
    values.push_back(std::nextafter(v, 0.0));
  }
  for (double v : values) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17);
    ASSERT_EQ(std::string(buf, r.ptr), fmt::format("{:.17g}", v)) << v;
  }
}

// The counts are those of the points: a summary of a hand-made list.
TEST(StreamSweep, SummaryCountsEveryStatus) {
  SweepSummary s;
  SweepPoint p;
  p.status = SweepStatus::ok;
  p.payload.max_payload = 3;
  s.add(p);
  p.payload.max_payload = 7;
  s.add(p);
  p.status = SweepStatus::invalid;
  p.payload.max_payload = 100;  // not an ok point: not the best
  s.add(p);
  p.status = SweepStatus::unbounded;
  s.add(p);
  EXPECT_EQ(s.points, 4u);
  EXPECT_EQ(s.ok, 2u);
  EXPECT_EQ(s.invalid, 1u);
  EXPECT_EQ(s.unbounded, 1u);
  EXPECT_EQ(s.infeasible, 0u);
  EXPECT_EQ(s.best_max_payload, 7);
}

}  // namespace
}  // namespace screwprop

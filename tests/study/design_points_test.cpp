// The column forms of study/design_points.hpp (payload_columns, for_each_payload_column_chunk) against
// payload_points: the same answers bit for bit and the same messages at the same indices, whatever the threads.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "screwprop/config/problem_file.hpp"
#include "screwprop/study/design_points.hpp"

namespace screwprop {
namespace {

const std::string kProblem = std::string(SCREWPROP_SOURCE_DIR) + "/problems/paper_maarco.yaml";

// Random designs over more than two chunks (not a multiple of one), some outside the domain: blade_tip
// sinkage with blade heights past the sinkage, and a few values out of range.
struct Designs {
  Problem problem = load_problem(kProblem, {"model.sinkage_reference=blade_tip"});
  std::vector<BatchKey> keys{*batch_key("drive.ballast_diameter"), *batch_key("drive.blade_height")};
  std::vector<double> d, h;
  Designs() {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> ud(0.02, 0.15), uh(0.002, 0.04);
    for (std::size_t i = 0; i < 2 * kDesignChunk + 123; ++i) {
      d.push_back(i % 997 == 5 ? -1.0 : ud(rng));
      h.push_back(i % 1009 == 7 ? std::nan("") : uh(rng));
    }
  }
};

TEST(PayloadColumns, EqualPayloadPointsAtEveryIndex) {
  const Designs s;
  const double* values[] = {s.d.data(), s.h.data()};
  for (const Substrate& sub : s.problem.substrates) {
    const DesignBatch batch{&s.problem.vehicle, &sub, s.keys, values, s.d.size()};
    const std::vector<PayloadPoint> points = payload_points(batch, 1);
    std::size_t invalid = 0, ok = 0;
    for (const auto& p : points) invalid += p.invalid, ok += !p.invalid && p.payload.status == PayloadStatus::ok;
    EXPECT_GT(invalid, 10u);
    EXPECT_GT(ok, 100u);
    for (int threads : {1, 2, 3}) {
      const std::size_t n = points.size();
      std::vector<unsigned char> state(n);
      std::vector<double> m(n), u(n);
      std::vector<int> evaluations(n);
      BatchMessages messages;
      payload_columns(batch, threads, {state.data(), m.data(), u.data(), evaluations.data(), &messages});
      std::size_t next = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const PayloadPoint& p = points[i];
        ASSERT_EQ(state[i], p.invalid ? kInvalidState : static_cast<unsigned char>(p.payload.status)) << i;
        if (p.invalid) {
          ASSERT_LT(next, messages.size());
          EXPECT_EQ(messages[next].first, i);
          EXPECT_EQ(messages[next].second, p.message);
          ++next;
          continue;
        }
        EXPECT_EQ(m[i], p.payload.max_payload) << i;
        EXPECT_EQ(u[i], p.payload.utilization_at_max) << i;
        EXPECT_EQ(evaluations[i], p.payload.evaluations) << i;
      }
      EXPECT_EQ(next, messages.size()) << threads << " threads";
    }
  }
}

TEST(PayloadColumns, ChunksComeInOrderWithTheirOwnMessages) {
  const Designs s;
  const double* values[] = {s.d.data(), s.h.data()};
  const Substrate& sub = s.problem.substrates.front();
  const DesignBatch batch{&s.problem.vehicle, &sub, s.keys, values, s.d.size()};
  const std::vector<PayloadPoint> points = payload_points(batch, 1);
  for (int threads : {1, 2}) {
    std::size_t seen = 0;
    for_each_payload_column_chunk(
        batch, threads,
        [&](std::size_t first, std::size_t count, const PayloadColumns& c) {
          ASSERT_EQ(first, seen);
          std::size_t next = 0;
          for (std::size_t k = 0; k < count; ++k) {
            const PayloadPoint& p = points[first + k];
            ASSERT_EQ(c.state[k], p.invalid ? kInvalidState : static_cast<unsigned char>(p.payload.status));
            if (p.invalid) {
              ASSERT_LT(next, c.messages->size());
              EXPECT_EQ((*c.messages)[next].first, k);
              EXPECT_EQ((*c.messages)[next].second, p.message);
              ++next;
            } else {
              EXPECT_EQ(c.max_payload[k], p.payload.max_payload);
              EXPECT_EQ(c.utilization[k], p.payload.utilization_at_max);
            }
          }
          EXPECT_EQ(next, c.messages->size());
          seen += count;
        },
        nullptr, 1000);  // chunks of 1000: several rounds, the last one short
    EXPECT_EQ(seen, points.size());
  }
}

}  // namespace
}  // namespace screwprop

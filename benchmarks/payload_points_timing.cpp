// The C++ side of benchmarks/python_payload_points.py: the library's own time for the maximum payload at the
// points of a CSV file (one column per key, SI values), on one thread, best of R repeats, two ways:
//   batch: study/design_points.hpp's payload_columns, the call the Python module's payload_points makes
//          (without the tier and with no fields but 'message');
//   loop:  a plain loop of DesignBatch::design and max_payload (the scalar reference).
// Prints one JSON line (seconds, and the sum of the ok payloads so that the caller can check the numbers).
// Not Google Benchmark: the script runs it once and compares the ratio within that one run.
//   payload_points_timing PROBLEM.yaml SUBSTRATE POINTS.csv [REPEATS]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "screwprop/config/errors.hpp"
#include "screwprop/config/problem_file.hpp"
#include "screwprop/model/design_batch.hpp"
#include "screwprop/model/payload.hpp"
#include "screwprop/study/design_points.hpp"

using namespace screwprop;

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::cerr << "usage: payload_points_timing PROBLEM.yaml SUBSTRATE POINTS.csv [REPEATS]\n";
    return 2;
  }
  const int repeats = argc > 4 ? std::max(1, std::stoi(argv[4])) : 7;
  try {
    const Problem problem = load_problem(argv[1]);
    const Substrate sub = select_substrates(problem, {argv[2]}).front();
    std::ifstream in(argv[3]);
    std::string line;
    if (!std::getline(in, line)) throw std::runtime_error(std::string(argv[3]) + ": empty");
    std::vector<BatchKey> keys;
    std::stringstream header(line);
    for (std::string k; std::getline(header, k, ',');) {
      const auto key = batch_key(k);
      if (!key) throw std::runtime_error("not a batch key: " + k);
      keys.push_back(*key);
    }
    std::vector<std::vector<double>> columns(keys.size());
    while (std::getline(in, line)) {
      std::stringstream row(line);
      std::string cell;
      for (auto& c : columns) {
        if (!std::getline(row, cell, ',')) throw std::runtime_error("short row: " + line);
        c.push_back(std::stod(cell));
      }
    }
    std::vector<const double*> values;
    for (const auto& c : columns) values.push_back(c.data());
    const std::size_t n = columns.front().size();
    const DesignBatch batch{&problem.vehicle, &sub, keys, values, n};

    double best_batch = 1e300, best_loop = 1e300, sum_batch = 0, sum_loop = 0;
    for (int r = 0; r < repeats; ++r) {
      auto t0 = std::chrono::steady_clock::now();
      std::vector<unsigned char> state(n);
      std::vector<double> payload(n), utilization(n);
      BatchMessages messages;
      payload_columns(batch, 1, {state.data(), payload.data(), utilization.data(), nullptr, &messages});
      best_batch = std::min(best_batch, seconds_since(t0));
      sum_batch = 0;
      for (std::size_t i = 0; i < n; ++i)
        if (state[i] == static_cast<unsigned char>(PayloadStatus::ok)) sum_batch += payload[i];

      t0 = std::chrono::steady_clock::now();
      double sum = 0;
      Vehicle v;
      Substrate s;
      std::string why;
      for (std::size_t i = 0; i < n; ++i) {
        if (!batch.design(i, v, s, why)) continue;
        try {
          const PayloadResult p = max_payload(v, s);
          if (p.status == PayloadStatus::ok) sum += p.max_payload;
        } catch (const std::exception&) {
          // outside the model's domain: an invalid point, as in the batch
        }
      }
      best_loop = std::min(best_loop, seconds_since(t0));
      sum_loop = sum;
    }
    std::printf("{\"points\": %zu, \"repeats\": %d, \"batch_s\": %.9g, \"loop_s\": %.9g, \"sum_batch_kg\": %.17g, "
                "\"sum_loop_kg\": %.17g}\n",
                n, repeats, best_batch, best_loop, sum_batch, sum_loop);
  } catch (const std::exception& e) {
    std::cerr << "payload_points_timing: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

#include "screwprop/study/design_points.hpp"

#include <algorithm>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace screwprop {

namespace {

std::size_t worker_count(int threads, std::size_t chunks) {
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t want = threads > 0 ? static_cast<std::size_t>(threads) : hw;
  return std::max<std::size_t>(1, std::min(want, chunks));
}

// Runs job(c) for c in [0, chunks) on `workers` threads (this one included); rethrows the first error after
// every worker has stopped. A thread that cannot start leaves its share to the others.
void run_parallel(std::size_t chunks, std::size_t workers, const std::function<void(std::size_t)>& job) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    for (std::size_t c = next.fetch_add(1); c < chunks && !stop.load(); c = next.fetch_add(1)) {
      try {
        job(c);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        stop = true;
      }
    }
  };
  std::vector<std::thread> pool;
  try {
    for (std::size_t t = 1; t < workers; ++t) pool.emplace_back(work);
  } catch (...) {
  }
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace

void for_each_payload_chunk(const DesignBatch& batch, int threads,
                            const std::function<void(std::size_t, std::span<const PayloadPoint>)>& sink,
                            const std::atomic<bool>* cancel, std::size_t chunk) {
  const std::size_t n = batch.size;
  chunk = std::max<std::size_t>(1, chunk);
  const std::size_t chunks = (n + chunk - 1) / chunk;
  const std::size_t workers = worker_count(threads, chunks);
  // A round computes `workers` chunks at once, then hands them to the sink in order.
  std::vector<std::vector<PayloadPoint>> buffers(workers, std::vector<PayloadPoint>(std::min(chunk, n)));
  for (std::size_t round = 0; round < chunks; round += workers) {
    if (cancel && cancel->load()) throw std::runtime_error("cancelled");
    const std::size_t in_round = std::min(workers, chunks - round);
    auto count_of = [&](std::size_t c) { return std::min(chunk, n - (round + c) * chunk); };
    run_parallel(in_round, workers, [&](std::size_t c) {
      payload_batch(batch, (round + c) * chunk, count_of(c), buffers[c].data());
    });
    for (std::size_t c = 0; c < in_round; ++c)
      sink((round + c) * chunk, std::span<const PayloadPoint>(buffers[c].data(), count_of(c)));
  }
}

// Every chunk computed in place in the answer (not through for_each_payload_chunk's buffers and a copy), as
// check_points does.
std::vector<PayloadPoint> payload_points(const DesignBatch& batch, int threads, const std::atomic<bool>* cancel) {
  std::vector<PayloadPoint> out(batch.size);
  const std::size_t chunks = (batch.size + kDesignChunk - 1) / kDesignChunk;
  run_parallel(chunks, worker_count(threads, chunks), [&](std::size_t c) {
    if (cancel && cancel->load()) throw std::runtime_error("cancelled");
    const std::size_t first = c * kDesignChunk;
    payload_batch(batch, first, std::min(kDesignChunk, batch.size - first), out.data() + first);
  });
  return out;
}

std::vector<CheckPoint> check_points(const DesignBatch& batch, int threads) {
  std::vector<CheckPoint> out(batch.size);
  const std::size_t chunks = (batch.size + kDesignChunk - 1) / kDesignChunk;
  run_parallel(chunks, worker_count(threads, chunks), [&](std::size_t c) {
    const std::size_t first = c * kDesignChunk;
    check_batch(batch, first, std::min(kDesignChunk, batch.size - first), out.data() + first);
  });
  return out;
}

SweepStatus point_status(const PayloadPoint& p) { return p.invalid ? SweepStatus::invalid : sweep_status(p.payload.status); }

}  // namespace screwprop

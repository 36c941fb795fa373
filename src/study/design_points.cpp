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

// Consecutive chunks of n designs in rounds of `workers` (worker_count) at once: compute(slot, first, count) on
// the workers, then deliver(slot, first, count) for each chunk of the round in order, on this thread. A slot
// is the chunk's place in its round, in [0, workers): the index of the caller's buffers.
void in_rounds(std::size_t n, std::size_t chunk, std::size_t workers, const std::atomic<bool>* cancel,
               const std::function<void(std::size_t, std::size_t, std::size_t)>& compute,
               const std::function<void(std::size_t, std::size_t, std::size_t)>& deliver) {
  const std::size_t chunks = (n + chunk - 1) / chunk;
  for (std::size_t round = 0; round < chunks; round += workers) {
    if (cancel && cancel->load()) throw std::runtime_error("cancelled");
    const std::size_t in_round = std::min(workers, chunks - round);
    auto first_of = [&](std::size_t c) { return (round + c) * chunk; };
    auto count_of = [&](std::size_t c) { return std::min(chunk, n - first_of(c)); };
    run_parallel(in_round, workers, [&](std::size_t c) { compute(c, first_of(c), count_of(c)); });
    for (std::size_t c = 0; c < in_round; ++c) deliver(c, first_of(c), count_of(c));
  }
}

}  // namespace

void for_each_payload_chunk(const DesignBatch& batch, int threads,
                            const std::function<void(std::size_t, std::span<const PayloadPoint>)>& sink,
                            const std::atomic<bool>* cancel, std::size_t chunk) {
  chunk = std::max<std::size_t>(1, chunk);
  const std::size_t workers = worker_count(threads, (batch.size + chunk - 1) / chunk);
  std::vector<std::vector<PayloadPoint>> buffers(workers, std::vector<PayloadPoint>(std::min(chunk, batch.size)));
  in_rounds(
      batch.size, chunk, workers, cancel,
      [&](std::size_t c, std::size_t first, std::size_t count) { payload_batch(batch, first, count, buffers[c].data()); },
      [&](std::size_t c, std::size_t first, std::size_t count) {
        sink(first, std::span<const PayloadPoint>(buffers[c].data(), count));
      });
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

void payload_columns(const DesignBatch& batch, int threads, const PayloadColumns& out, const std::atomic<bool>* cancel) {
  const std::size_t chunks = (batch.size + kDesignChunk - 1) / kDesignChunk;
  // Each chunk's messages apart (indices within the chunk), joined in order at the end.
  std::vector<BatchMessages> messages(out.messages ? chunks : 0);
  run_parallel(chunks, worker_count(threads, chunks), [&](std::size_t c) {
    if (cancel && cancel->load()) throw std::runtime_error("cancelled");
    const std::size_t first = c * kDesignChunk;
    auto at = [&](auto* column) { return column ? column + first : nullptr; };
    const PayloadColumns part{out.state + first, at(out.max_payload), at(out.utilization), at(out.evaluations),
                              out.messages ? &messages[c] : nullptr};
    payload_batch(batch, first, std::min(kDesignChunk, batch.size - first), part);
  });
  for (std::size_t c = 0; c < messages.size(); ++c)
    for (auto& [j, text] : messages[c]) out.messages->emplace_back(c * kDesignChunk + j, std::move(text));
}

void for_each_payload_column_chunk(
    const DesignBatch& batch, int threads,
    const std::function<void(std::size_t first, std::size_t count, const PayloadColumns& columns)>& sink,
    const std::atomic<bool>* cancel, std::size_t chunk) {
  chunk = std::max<std::size_t>(1, chunk);
  const std::size_t workers = worker_count(threads, (batch.size + chunk - 1) / chunk);
  const std::size_t size = std::min(chunk, batch.size);
  struct Buffers {
    std::vector<unsigned char> state;
    std::vector<double> max_payload, utilization;
    BatchMessages messages;
  };
  std::vector<Buffers> buffers(workers, Buffers{std::vector<unsigned char>(size), std::vector<double>(size),
                                                std::vector<double>(size), {}});
  auto columns = [&](Buffers& b) {
    return PayloadColumns{b.state.data(), b.max_payload.data(), b.utilization.data(), nullptr, &b.messages};
  };
  in_rounds(
      batch.size, chunk, workers, cancel,
      [&](std::size_t c, std::size_t first, std::size_t count) {
        buffers[c].messages.clear();
        payload_batch(batch, first, count, columns(buffers[c]));
      },
      [&](std::size_t c, std::size_t first, std::size_t count) { sink(first, count, columns(buffers[c])); });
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

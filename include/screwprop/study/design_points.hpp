#pragma once
// The batch evaluation of model/design_batch.hpp over many designs: chunks on worker threads, delivered in
// order so that a caller can stream them (a sweep's CSV rows) with memory of a few chunks, not of the batch.
#include <atomic>
#include <cstddef>
#include <functional>
#include <span>
#include <vector>

#include "screwprop/model/design_batch.hpp"
#include "screwprop/study/sweep.hpp"

namespace screwprop {

/// Designs per chunk of the streaming calls (a few hundred kB of results).
inline constexpr std::size_t kDesignChunk = 4096;

/// Calls `sink(first, points)` for consecutive chunks of the batch's maximum payloads, in order. `threads`
/// workers (0: the hardware's) compute the chunks; an error of the model or of `sink` is rethrown after they
/// have stopped. `cancel`, when set, stops between chunks with std::runtime_error.
void for_each_payload_chunk(const DesignBatch& batch, int threads,
                            const std::function<void(std::size_t first, std::span<const PayloadPoint>)>& sink,
                            const std::atomic<bool>* cancel = nullptr, std::size_t chunk = kDesignChunk);

/// Every design's maximum payload (for_each_payload_chunk collected).
std::vector<PayloadPoint> payload_points(const DesignBatch& batch, int threads = 1,
                                         const std::atomic<bool>* cancel = nullptr);
/// Every design's maximum payload into columns of batch.size elements (design_batch.hpp's PayloadColumns; the
/// indices of `out.messages` are the batch's), chunks computed in place on `threads` workers (0: the hardware's).
/// The answers are payload_points' without a per-design struct.
void payload_columns(const DesignBatch& batch, int threads, const PayloadColumns& out,
                     const std::atomic<bool>* cancel = nullptr);

/// Calls `sink(first, count, columns)` for consecutive chunks of the batch's maximum payloads, in order, as
/// for_each_payload_chunk does, but with column answers: state, max_payload, utilization and messages (indices
/// within the chunk), valid during the call.
void for_each_payload_column_chunk(
    const DesignBatch& batch, int threads,
    const std::function<void(std::size_t first, std::size_t count, const PayloadColumns& columns)>& sink,
    const std::atomic<bool>* cancel = nullptr, std::size_t chunk = kDesignChunk);

/// Every design's failure check at its own payload.
std::vector<CheckPoint> check_points(const DesignBatch& batch, int threads = 1);

/// The point status of a batch answer: `invalid`, or the payload's status.
SweepStatus point_status(const PayloadPoint& p);

}  // namespace screwprop

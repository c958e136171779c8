// Bead offsets from another thread to the haptic tick: a single-producer single-consumer
// ring that never blocks and never allocates (Lamport's queue with C++11 atomics).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

namespace otf::feedback {

struct TimedOffset {
    double time_s;
    double offset_um[3];
};

class OffsetRing {
public:
    static constexpr std::size_t capacity = 64;

    // The producer: false when full (the offset is dropped).
    bool push(const TimedOffset& value) noexcept {
        const std::uint64_t head = head_.load(std::memory_order_relaxed);
        if (head - tail_.load(std::memory_order_acquire) >= capacity) return false;
        cells_[head % capacity] = value;
        head_.store(head + 1, std::memory_order_release);
        return true;
    }
    // The consumer.
    bool pop(TimedOffset* out) noexcept {
        const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
        if (tail == head_.load(std::memory_order_acquire)) return false;
        *out = cells_[tail % capacity];
        tail_.store(tail + 1, std::memory_order_release);
        return true;
    }

private:
    std::array<TimedOffset, capacity> cells_{};
    alignas(64) std::atomic<std::uint64_t> head_{0};
    alignas(64) std::atomic<std::uint64_t> tail_{0};
};

}  // namespace otf::feedback

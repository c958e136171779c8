// The session's events (otforce/session.h): a bounded multi-producer multi-consumer queue
// that never blocks and never allocates after construction (D. Vyukov's bounded MPMC
// queue: each cell's sequence number says whether it is free for the producer of a given
// turn or full for its consumer). The haptic and camera threads push; any thread pops.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "otforce/session.h"

namespace otf::session {

class EventQueue {
public:
    explicit EventQueue(std::size_t capacity);  // a power of two

    // Stamps the event with the next sequence number and queues it; a full queue drops it
    // and counts the drop, so the sequence shows a gap where it was.
    void push(otf_session_event event) noexcept;
    bool pop(otf_session_event* out) noexcept;
    std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

private:
    struct Cell {
        std::atomic<std::uint64_t> turn{0};
        otf_session_event event{};
    };
    std::vector<Cell> cells_;
    std::uint64_t mask_;
    alignas(64) std::atomic<std::uint64_t> head_{0};  // next cell to fill
    alignas(64) std::atomic<std::uint64_t> tail_{0};  // next cell to drain
    std::atomic<std::uint64_t> sequence_{0};
    std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace otf::session

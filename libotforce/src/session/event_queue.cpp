#include "session/event_queue.hpp"

namespace otf::session {

EventQueue::EventQueue(std::size_t capacity) : cells_(capacity), mask_(capacity - 1) {
    for (std::size_t i = 0; i < capacity; ++i) cells_[i].turn.store(i, std::memory_order_relaxed);
}

void EventQueue::push(otf_session_event event) noexcept {
    event.struct_size = sizeof event;
    event.sequence = sequence_.fetch_add(1, std::memory_order_relaxed) + 1;
    std::uint64_t position = head_.load(std::memory_order_relaxed);
    for (;;) {
        Cell& cell = cells_[position & mask_];
        const std::uint64_t turn = cell.turn.load(std::memory_order_acquire);
        if (turn == position) {
            if (head_.compare_exchange_weak(position, position + 1, std::memory_order_relaxed)) {
                cell.event = event;
                cell.turn.store(position + 1, std::memory_order_release);
                return;
            }
        } else if (turn < position) {  // the cell still holds an event from a lap ago: full
            dropped_.fetch_add(1, std::memory_order_relaxed);
            return;
        } else {
            position = head_.load(std::memory_order_relaxed);
        }
    }
}

bool EventQueue::pop(otf_session_event* out) noexcept {
    std::uint64_t position = tail_.load(std::memory_order_relaxed);
    for (;;) {
        Cell& cell = cells_[position & mask_];
        const std::uint64_t turn = cell.turn.load(std::memory_order_acquire);
        if (turn == position + 1) {
            if (tail_.compare_exchange_weak(position, position + 1, std::memory_order_relaxed)) {
                *out = cell.event;
                cell.turn.store(position + mask_ + 1, std::memory_order_release);
                return true;
            }
        } else if (turn < position + 1) {
            return false;  // empty
        } else {
            position = tail_.load(std::memory_order_relaxed);
        }
    }
}

}  // namespace otf::session

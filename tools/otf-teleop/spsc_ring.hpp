// A bounded single-producer single-consumer queue: the haptic thread hands rows and events
// to ordinary threads without locking, waiting or allocating; a full queue refuses the
// item, and the producer counts it.
#pragma once

#include <atomic>
#include <cstddef>
#include <vector>

namespace otf::teleop {

template <class T>
class SpscRing {
public:
    explicit SpscRing(std::size_t capacity) : items_(capacity + 1) {}

    bool push(const T& item) noexcept {
        const std::size_t head = head_.load(std::memory_order_relaxed);
        const std::size_t next = (head + 1) % items_.size();
        if (next == tail_.load(std::memory_order_acquire)) return false;
        items_[head] = item;
        head_.store(next, std::memory_order_release);
        return true;
    }

    bool pop(T* out) noexcept {
        const std::size_t tail = tail_.load(std::memory_order_relaxed);
        if (tail == head_.load(std::memory_order_acquire)) return false;
        *out = items_[tail];
        tail_.store((tail + 1) % items_.size(), std::memory_order_release);
        return true;
    }

private:
    std::vector<T> items_;
    alignas(64) std::atomic<std::size_t> head_{0};
    alignas(64) std::atomic<std::size_t> tail_{0};
};

}  // namespace otf::teleop

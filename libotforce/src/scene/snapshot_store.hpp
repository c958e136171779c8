// Publishing immutable scene snapshots from a writer to readers that must never block.
//
// The camera thread (the writer) builds a new Snapshot and publishes it; the 1 kHz haptic
// thread (a reader) picks up the newest one at the start of every tick. Readers take no
// lock and never allocate: a reader announces the snapshot it is about to use in its own
// hazard slot, then checks it is still the current one (Michael 2004, hazard pointers).
// The writer frees a retired snapshot only once no hazard slot names it. Writers serialise
// on a mutex, which readers never touch after they are registered.
#pragma once

#include <algorithm>
#include <atomic>
#include <memory>
#include <mutex>
#include <vector>

namespace otf {

template <class Snapshot>
class SnapshotStore {
public:
    class Reader {
    public:
        explicit Reader(std::shared_ptr<SnapshotStore> store) : store_(std::move(store)) {
            store_->attach(&hazard_);
        }
        ~Reader() { store_->detach(&hazard_); }
        Reader(const Reader&) = delete;
        Reader& operator=(const Reader&) = delete;

        // The newest snapshot; valid until the next acquire() on this reader. Lock-free: the
        // loop repeats only if a publish lands between the two loads.
        const Snapshot* acquire() noexcept {
            const Snapshot* s = store_->current_.load(std::memory_order_acquire);
            for (;;) {
                hazard_.store(s, std::memory_order_seq_cst);
                const Snapshot* again = store_->current_.load(std::memory_order_seq_cst);
                if (again == s) return s;
                s = again;
            }
        }

    private:
        std::shared_ptr<SnapshotStore> store_;
        std::atomic<const Snapshot*> hazard_{nullptr};
    };

    explicit SnapshotStore(std::unique_ptr<const Snapshot> initial) {
        current_.store(initial.get());
        owned_.push_back(std::move(initial));
    }

    // Makes `next` the current snapshot and frees every older one no reader holds.
    void publish(std::unique_ptr<const Snapshot> next) {
        std::lock_guard<std::mutex> lock(mutex_);
        current_.store(next.get(), std::memory_order_seq_cst);
        owned_.push_back(std::move(next));
        collect();
    }

    // The current snapshot, for writers and other non-real-time callers.
    template <class Use>
    auto with_current(Use&& use) const {
        std::lock_guard<std::mutex> lock(mutex_);
        return use(*current_.load());
    }

private:
    void attach(std::atomic<const Snapshot*>* hazard) {
        std::lock_guard<std::mutex> lock(mutex_);
        hazards_.push_back(hazard);
    }
    void detach(std::atomic<const Snapshot*>* hazard) {
        std::lock_guard<std::mutex> lock(mutex_);
        hazards_.erase(std::remove(hazards_.begin(), hazards_.end(), hazard), hazards_.end());
        collect();
    }
    // Called with mutex_ held. The newest snapshot is always kept.
    void collect() {
        const Snapshot* current = current_.load();
        auto held = [&](const Snapshot* s) {
            if (s == current) return true;
            for (const auto* h : hazards_)
                if (h->load(std::memory_order_seq_cst) == s) return true;
            return false;
        };
        owned_.erase(std::remove_if(owned_.begin(), owned_.end(),
                                    [&](const std::unique_ptr<const Snapshot>& s) {
                                        return !held(s.get());
                                    }),
                     owned_.end());
    }

    std::atomic<const Snapshot*> current_{nullptr};
    mutable std::mutex mutex_;
    std::vector<std::unique_ptr<const Snapshot>> owned_;  // current plus retired-but-held
    std::vector<std::atomic<const Snapshot*>*> hazards_;
};

}  // namespace otf

// The trial log (README, "Trial log"): one CSV row per haptic tick, streamed to disk from
// the first tick, so that a crash or a kill loses at most the last second. The haptic
// thread hands rows over a bounded lock-free queue; a writer thread of its own formats
// them, flushes at least every second and syncs the file to disk when the log is closed.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <string>
#include <thread>

#include "otf-teleop/spsc_ring.hpp"

namespace otf::teleop {

struct LogRow {
    double t_s;
    double stylus_mm[3], stage_um[3], trapped_um[3], bead_um[3];
    double force_N[3], field_N[3], fixture_N[3], drag_N[3];
    std::uint32_t flags;
    std::uint32_t lost_periods;
    std::int32_t event;  // otf_session_event_kind of the first event in this tick, or 0
};

class TrialLog {
public:
    // Opens (creates or truncates) path and writes the header at once: an unwritable path
    // is an error before the session starts. An empty path logs nothing.
    explicit TrialLog(const std::string& path);
    ~TrialLog();
    TrialLog(const TrialLog&) = delete;
    TrialLog& operator=(const TrialLog&) = delete;

    // The haptic thread: never blocks; a full queue drops the row and counts it.
    void add(const LogRow& row) noexcept;
    // Writes what is queued, flushes and syncs the file, and stops the writer. Idempotent;
    // throws if the file could not be written.
    void close();

    std::uint64_t rows() const { return written_.load(); }
    std::uint64_t dropped() const { return dropped_.load(); }

private:
    void write_loop();
    void write(const LogRow& row);

    std::string path_;
    std::FILE* file_ = nullptr;
    SpscRing<LogRow> queue_;
    std::atomic<bool> stop_{false};
    std::atomic<std::uint64_t> written_{0}, dropped_{0};
    bool failed_ = false;
    std::thread writer_;
};

}  // namespace otf::teleop

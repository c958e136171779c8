#include "otf-teleop/trial_log.hpp"

#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

#include "cli/cli.hpp"
#include "otforce/session.h"

namespace otf::teleop {

namespace {

// 16 s of rows at 1 kHz: the writer drains every 10 ms, so only a stalled disk fills it.
constexpr std::size_t queue_rows = 16384;

const char* const header =
    "t_s,stylus_x_mm,stylus_y_mm,stylus_z_mm,stage_x_um,stage_y_um,stage_z_um,"
    "trapped_x_um,trapped_y_um,trapped_z_um,bead_x_um,bead_y_um,bead_z_um,"
    "force_x_N,force_y_N,force_z_N,field_x_N,field_y_N,field_z_N,"
    "fixture_x_N,fixture_y_N,fixture_z_N,drag_x_N,drag_y_N,drag_z_N,flags,lost_periods,event";

const char* event_name(std::int32_t kind) {
    switch (kind) {
        case OTF_EVENT_ENGAGED: return "engage";
        case OTF_EVENT_DISENGAGED: return "clutch";
        case OTF_EVENT_BOUND: return "bound";
        case OTF_EVENT_ESCAPED: return "escaped";
        case OTF_EVENT_FAULT: return "fault";
        case OTF_EVENT_CLEARED: return "cleared";
        case OTF_EVENT_SPHERE_ADDED: return "sphere added";
        case OTF_EVENT_SPHERE_LOST: return "sphere lost";
        case OTF_EVENT_FINISHED: return "finished";
        default: return "";
    }
}

}  // namespace

TrialLog::TrialLog(const std::string& path) : path_(path), queue_(queue_rows) {
    if (path.empty()) return;
    file_ = std::fopen(path.c_str(), "w");
    if (file_ == nullptr)
        throw otf::cli::InputError(path + ": cannot write the trial log: " + std::strerror(errno));
    std::fprintf(file_, "%s\n", header);
    std::fflush(file_);
    writer_ = std::thread([this] { write_loop(); });
}

TrialLog::~TrialLog() {
    try {
        close();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "otf-teleop: %s\n", e.what());
    }
}

void TrialLog::add(const LogRow& row) noexcept {
    if (file_ == nullptr) return;
    if (!queue_.push(row)) dropped_.fetch_add(1, std::memory_order_relaxed);
}

void TrialLog::write(const LogRow& r) {
    std::fprintf(file_, "%.4f", r.t_s);
    for (const double* v : {r.stylus_mm, r.stage_um, r.trapped_um, r.bead_um, r.force_N, r.field_N,
                            r.fixture_N, r.drag_N})
        std::fprintf(file_, ",%.6g,%.6g,%.6g", v[0], v[1], v[2]);
    std::fprintf(file_, ",%u,%u,%s\n", r.flags, r.lost_periods, event_name(r.event));
    written_.fetch_add(1, std::memory_order_relaxed);
}

void TrialLog::write_loop() {
    auto flushed = std::chrono::steady_clock::now();
    LogRow row;
    for (;;) {
        const bool stopping = stop_.load();
        while (queue_.pop(&row)) write(row);
        if (std::chrono::steady_clock::now() - flushed >= std::chrono::milliseconds(500)) {
            if (std::fflush(file_) != 0) failed_ = true;
            flushed = std::chrono::steady_clock::now();
        }
        if (stopping) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
}

void TrialLog::close() {
    if (file_ == nullptr) return;
    stop_ = true;
    if (writer_.joinable()) writer_.join();
    const bool written = !failed_ && std::fflush(file_) == 0 && fsync(fileno(file_)) == 0;
    const bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    if (!written || !closed) throw std::runtime_error(path_ + ": cannot write the trial log: " + std::strerror(errno));
}

}  // namespace otf::teleop

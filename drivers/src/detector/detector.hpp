// The position-detector front: opens a backend by URI, polls a device that must be polled
// (comedi:) from an I/O thread of the handle's own, and faults the handle on any device
// failure (otforce/device.h).
//
// The caller's 1 kHz loop never waits for a conversion: read() of a polled backend only
// loads the I/O thread's newest sample (haptic/latest.hpp, no lock) and checks its age; a
// sample older than timeout_s means the thread is stuck in the driver, a stall.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "detector/backend.hpp"
#include "haptic/latest.hpp"

namespace otf::drivers {

struct DetectorReading {
    DetectorSample sample;
    std::uint64_t skipped = 0;  // since open
};

class Detector {
public:
    Detector(const std::string& uri, double timeout_s, const DetectorGeometry& geometry);
    Detector(std::unique_ptr<DetectorBackend> backend, double timeout_s);
    ~Detector();
    Detector(const Detector&) = delete;
    Detector& operator=(const Detector&) = delete;

    const std::vector<DetectorChannel>& channels() const { return backend_->channels(); }
    DetectorReading read();
    int fault() const { return fault_.load(std::memory_order_acquire); }
    DeviceInfo device_info() const { return backend_->device_info(); }
    int unit() const { return backend_->unit(); }

private:
    void record_fault(int status, const std::string& message);
    [[noreturn]] void throw_fault();
    DetectorSample checked(const DetectorSample& sample) const;
    void io_loop();

    std::unique_ptr<DetectorBackend> backend_;
    const double timeout_s_;
    std::mutex mutex_;  // the backend of an unpolled source; the reads' bookkeeping; the fault
    std::atomic<int> fault_{0};
    bool fault_reported_ = false;
    std::string fault_message_;
    bool have_read_ = false;
    std::uint64_t last_index_ = 0, skipped_ = 0;
    Latest<DetectorSample> newest_;
    std::atomic<bool> stopping_{false};
    std::thread io_;
};

}  // namespace otf::drivers

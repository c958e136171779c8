#include "detector/detector.hpp"

#include <algorithm>
#include <cmath>

#include "clock.hpp"
#include "core/error.hpp"
#include "uri/uri.hpp"

namespace otf::drivers {

namespace {

std::unique_ptr<DetectorBackend> open_backend(const Uri& uri, double timeout_s, const DetectorGeometry& geometry) {
    if (uri.scheme() == "comedi") return open_comedi_detector(uri);
    if (uri.scheme() == "sim") return open_sim_detector(uri);
    if (uri.scheme() == "replay") return open_replay_detector(uri);
    if (uri.scheme().rfind("roi+", 0) == 0) return open_camera_detector(uri.text(), geometry, timeout_s);
    throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': unknown detector scheme '" +
                                       uri.scheme() + ":' (known: comedi:, sim:, replay:, roi+CAMERA)");
}

}  // namespace

Detector::Detector(const std::string& uri, double timeout_s, const DetectorGeometry& geometry)
    : Detector(open_backend(Uri(uri), timeout_s, geometry), timeout_s) {}

Detector::Detector(std::unique_ptr<DetectorBackend> backend, double timeout_s)
    : backend_(std::move(backend)), timeout_s_(timeout_s) {
    if (!backend_->polled()) return;
    // The first conversion at open: a device that cannot convert is refused here.
    newest_.store(checked(backend_->sample()));
    io_ = std::thread([this] { io_loop(); });
}

Detector::~Detector() {
    if (!io_.joinable()) return;
    stopping_.store(true, std::memory_order_release);
    io_.join();
}

// A value that is not a finite number would reach the force as a position: a fault.
DetectorSample Detector::checked(const DetectorSample& sample) const {
    if (sample.count != static_cast<int>(backend_->channels().size()))
        throw Error(OTF_E_INTERNAL, "the detector backend returned " + std::to_string(sample.count) +
                                        " channels, not " + std::to_string(backend_->channels().size()));
    for (int c = 0; c < sample.count; ++c)
        if (!std::isfinite(sample.volts[c]))
            throw Error(OTF_E_PROTOCOL, "channel " + backend_->channels()[c].name +
                                            " read a value that is not a finite number");
    return sample;
}

void Detector::record_fault(int status, const std::string& message) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (fault_.load(std::memory_order_relaxed) != 0) return;
    fault_message_ = message;
    fault_.store(status, std::memory_order_release);
}

// With mutex_ held: the first call after a fault found elsewhere (the I/O thread) returns
// the fault's own status, every later one OTF_E_FAULTED.
void Detector::throw_fault() {
    const int status = fault_.load(std::memory_order_acquire);
    if (!fault_reported_) {
        fault_reported_ = true;
        throw Error(static_cast<otf_status>(status), fault_message_);
    }
    throw Error(OTF_E_FAULTED, "the detector faulted earlier (" + fault_message_ + ")");
}

void Detector::io_loop() {
    const double period_s = backend_->period_s();
    double next_s = monotonic_s();
    while (!stopping_.load(std::memory_order_acquire)) {
        try {
            newest_.store(checked(backend_->sample()));
        } catch (const Error& e) {
            record_fault(e.status(), std::string("sample: ") + e.what());
            return;
        } catch (const std::exception& e) {
            record_fault(OTF_E_INTERNAL, std::string("sample: ") + e.what());
            return;
        }
        // One sample per period; after a late one, no burst to catch up.
        next_s += period_s;
        const double now_s = monotonic_s();
        if (next_s < now_s - period_s) next_s = now_s;
        sleep_until(next_s);
    }
}

DetectorReading Detector::read() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (fault_.load(std::memory_order_acquire) != 0) throw_fault();
    DetectorSample sample;
    if (backend_->polled()) {
        sample = newest_.load();
        // A camera's newest frame says the thread is alive even when it showed no bead.
        const double age_s = monotonic_s() - std::max(sample.time_s, sample.alive_s);
        if (age_s > timeout_s_) {
            fault_message_ = "read: the newest sample is " + Uri::format(age_s) +
                             " s old: the I/O thread has brought none for more than timeout_s (" +
                             Uri::format(timeout_s_) + " s); the driver is stuck";
            fault_reported_ = true;
            fault_.store(OTF_E_STALLED, std::memory_order_release);
            throw Error(OTF_E_STALLED, fault_message_);
        }
    } else {
        try {
            sample = checked(backend_->sample());
        } catch (const Error& e) {
            if (e.status() == OTF_E_END_OF_STREAM) throw;
            fault_message_ = std::string("read: ") + e.what();
            fault_reported_ = true;
            fault_.store(e.status(), std::memory_order_release);
            throw;
        }
    }
    if (have_read_ && sample.index > last_index_) skipped_ += sample.index - last_index_ - 1;
    if (!have_read_) skipped_ = sample.index;
    have_read_ = true;
    last_index_ = sample.index;
    return {sample, skipped_};
}

}  // namespace otf::drivers

// What a position-detector backend does; the Detector front (detector.hpp) adds the I/O
// thread of a device that must be polled, the age check, fault holding and locking.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "otforce/detector.h"
#include "stage/backend.hpp"

namespace otf::drivers {

constexpr int max_detector_channels = 8;  // OTF_DETECTOR_MAX_CHANNELS

// One sample of every channel; plain data, so the I/O thread can hand it over without a
// lock (haptic/latest.hpp).
struct DetectorSample {
    double time_s = 0;            // CLOCK_MONOTONIC (a sim: world's clock)
    std::uint64_t index = 0;      // the source's sample number
    int count = 0;                // channels filled in volts (um for a camera)
    std::uint32_t saturated = 0;  // bit c: channel c at an end of its range
    std::array<double, max_detector_channels> volts{};
    // A camera (roi+): the newest frame's time, with or without the bead, which is what
    // the front's age check wants; the frames without it and those the camera dropped,
    // since open; the detection of this sample's frame; its latency.
    double alive_s = 0;
    std::uint64_t undetected = 0, dropped = 0;
    double detect_s = 0, latency_s = 0;
};

// The rig's geometry a camera source needs (otf_detector_options); NaN: unknown.
struct DetectorGeometry {
    std::array<double, 3> beam_camera_um;
    double pixel_size_um;
};

struct DetectorChannel {
    std::string name;
    double min_V = 0, max_V = 0;
};

class DetectorBackend {
public:
    virtual ~DetectorBackend() = default;
    // Fixed after the constructor.
    virtual const std::vector<DetectorChannel>& channels() const = 0;
    // A polled device (comedi:): the front calls sample() from an I/O thread every
    // period_s() and hands the caller the newest. Otherwise sample() runs in the caller's
    // read and must not wait on a device.
    virtual bool polled() const { return false; }
    virtual double period_s() const { return 0; }
    // One sample of every channel, as of now. A recording that has no more rows throws
    // OTF_E_END_OF_STREAM; any other Error faults the handle.
    virtual DetectorSample sample() = 0;
    virtual DeviceInfo device_info() const { return {}; }
    virtual int unit() const { return OTF_DETECTOR_UNIT_VOLTS; }
};

std::unique_ptr<DetectorBackend> open_comedi_detector(const Uri& uri);
std::unique_ptr<DetectorBackend> open_sim_detector(const Uri& uri);
std::unique_ptr<DetectorBackend> open_replay_detector(const Uri& uri);
// roi+CAMERA: uri is the whole detector URI.
std::unique_ptr<DetectorBackend> open_camera_detector(const std::string& uri, const DetectorGeometry& geometry,
                                                      double timeout_s);

}  // namespace otf::drivers

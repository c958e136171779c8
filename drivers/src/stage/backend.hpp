// What a stage backend does; the Stage front (stage.hpp) adds clamping, fault holding,
// locking and the stream thread on top, so each backend only speaks its protocol.
#pragma once

#include <array>
#include <memory>
#include <string>

namespace otf::drivers {

class Uri;
using Xyz = std::array<double, 3>;

struct Travel {
    Xyz min_um;
    Xyz max_um;
};

class StageBackend {
public:
    virtual ~StageBackend() = default;
    // The travel the device reports (read once, at open).
    virtual Travel travel() = 0;
    // Sends the setpoints of the axes in `axes` (otf_axis_bit mask; at least one bit).
    // Every value lies within travel(); the front clamps first.
    virtual void move(const Xyz& setpoint_um, int axes) = 0;
    // The measured position.
    virtual Xyz position() = 0;
};

// Backends, by URI scheme. Each opens the device and brings it to closed loop + remote.
std::unique_ptr<StageBackend> open_jena_nv40(const Uri& uri, double timeout_s);
std::unique_ptr<StageBackend> open_pi_gcs(const Uri& uri, double timeout_s);
std::unique_ptr<StageBackend> open_sim_stage(const Uri& uri);

}  // namespace otf::drivers

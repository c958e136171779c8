// What a haptic backend does; the Haptic front (haptic.hpp) adds saturation, fault
// handling (force to zero) and locking.
#pragma once

#include <memory>

#include "stage/backend.hpp"

namespace otf::drivers {

struct HapticSample {
    Xyz position_mm{};
    Xyz velocity_mm_s{};
    int buttons = 0;
};

struct HapticLimits {
    double max_force_N;
    double damping_N_s_per_mm;
    double stiffness_N_per_mm;
};

class HapticBackend {
public:
    virtual ~HapticBackend() = default;
    virtual HapticLimits limits() const = 0;
    virtual HapticSample read() = 0;
    // force_N is already saturated at limits().max_force_N.
    virtual void set_force(const Xyz& force_N) = 0;
};

std::unique_ptr<HapticBackend> open_sim_haptic(const Uri& uri);
std::unique_ptr<HapticBackend> open_openhaptics(const Uri& uri, double timeout_s);
std::unique_ptr<HapticBackend> open_haply2diy(const Uri& uri, double timeout_s);

// The Haply protocol over any byte link, as for the stages (stage/backend.hpp).
std::unique_ptr<HapticBackend> haply2diy_over(std::unique_ptr<ByteLink> link, int device_id,
                                              HapticLimits limits, double timeout_s);

// The limits a URI gives with max_force_N, damping_N_s_per_mm and stiffness_N_per_mm.
HapticLimits limits_from_uri(const Uri& uri, const HapticLimits& defaults);

}  // namespace otf::drivers

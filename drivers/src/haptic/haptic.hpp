// The haptic front: opens a backend by URI, saturates forces at the device maximum, and
// on any device failure faults the handle and sets the force to zero.
#pragma once

#include <memory>
#include <mutex>
#include <string>

#include "haptic/backend.hpp"

namespace otf::drivers {

class Haptic {
public:
    Haptic(const std::string& uri, double timeout_s);
    explicit Haptic(std::unique_ptr<HapticBackend> backend);
    ~Haptic();
    Haptic(const Haptic&) = delete;
    Haptic& operator=(const Haptic&) = delete;

    const HapticLimits& limits() const { return limits_; }
    HapticSample read();
    Xyz set_force(const Xyz& force_N);
    int fault() const;

private:
    template <class Call>
    auto talk(const char* what, Call&& call);

    std::unique_ptr<HapticBackend> backend_;
    HapticLimits limits_{};
    mutable std::mutex mutex_;
    int fault_ = 0;
    std::string fault_message_;
};

}  // namespace otf::drivers

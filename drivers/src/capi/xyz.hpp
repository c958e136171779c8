// Argument checks the driver entry points share: one-point xyz arrays with capacities
// and the timeout option.
#pragma once

#include <cstddef>
#include <string>

#include "core/error.hpp"
#include "stage/backend.hpp"

namespace otf::drivers {

inline double* require_points(const char* name, double* out, std::size_t capacity,
                              std::size_t needed) {
    if (out == nullptr) throw Error(OTF_E_NULL, std::string(name) + " is NULL");
    if (capacity < needed)
        throw Error(OTF_E_CAPACITY, std::string(name) + " holds " + std::to_string(capacity) +
                                        " points; " + std::to_string(needed) + " are needed");
    return out;
}

inline Xyz read_xyz(const double* xyz) { return {xyz[0], xyz[1], xyz[2]}; }

inline void write_xyz(double* out, const Xyz& xyz) {
    for (int i = 0; i < 3; ++i) out[i] = xyz[i];
}

// Every device wait is bounded: timeout_s in (0, 60].
inline double require_timeout(double timeout_s) {
    require_positive("timeout_s", timeout_s);
    if (timeout_s > 60.0)
        throw Error(OTF_E_DOMAIN, "timeout_s is " + std::to_string(timeout_s) +
                                      "; it must be at most 60 s");
    return timeout_s;
}

}  // namespace otf::drivers

// What the driver entry points share: one-point xyz arrays with capacities, and the
// option structs of the device handles, which all have the shape {struct_size, timeout_s}.
#pragma once

#include <array>
#include <cstddef>
#include <string>

#include "core/error.hpp"
#include "core/options.hpp"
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

// A flat record (the LabVIEW calls): out_values must hold at least `count` doubles, checked
// before the device is touched, so a refused call consumes no frame or sample.
inline double* require_flat(double* out_values, std::size_t out_capacity, std::size_t count,
                            const char* count_name) {
    if (out_values == nullptr) throw Error(OTF_E_NULL, "out_values is NULL");
    if (out_capacity < count)
        throw Error(OTF_E_CAPACITY, "out_values holds " + std::to_string(out_capacity) +
                                        " values; " + count_name + " = " + std::to_string(count) +
                                        " are needed");
    return out_values;
}

// snprintf-style copy of text into a caller's buffer; returns the full length.
inline int copy_text(char* buf, std::size_t buf_len, const std::string& text) {
    if (buf != nullptr && buf_len > 0) {
        const std::size_t n = text.size() < buf_len - 1 ? text.size() : buf_len - 1;
        text.copy(buf, n);
        buf[n] = '\0';
    }
    return static_cast<int>(text.size());
}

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

template <class Options>
const std::array<FieldSpan, 2>& timeout_option_fields() {
    static const std::array<FieldSpan, 2> fields = {OTF_FIELD(Options, struct_size),
                                                    OTF_FIELD(Options, timeout_s)};
    return fields;
}

template <class Options>
Options timeout_option_defaults(double timeout_s) {
    Options o{};
    o.struct_size = sizeof o;
    o.timeout_s = timeout_s;
    return o;
}

template <class Options>
void init_timeout_options(const char* name, Options* opts, std::uint32_t size, double timeout_s) {
    if (opts == nullptr) throw Error(OTF_E_NULL, "opts is NULL");
    write_options(name, opts, size, timeout_option_defaults<Options>(timeout_s),
                  timeout_option_fields<Options>());
}

// The timeout of the caller's options (NULL: the default), checked.
template <class Options>
double read_timeout(const char* name, const Options* opts, double timeout_s) {
    return require_timeout(read_options(name, opts, timeout_option_defaults<Options>(timeout_s),
                                        timeout_option_fields<Options>())
                               .timeout_s);
}

}  // namespace otf::drivers

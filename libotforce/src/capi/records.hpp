// Arrays of records (otforce/vision.h "Records"): element i lies at i * record_size bytes,
// and each element follows the struct_size rules of an option struct, with record_size as
// its size.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "core/options.hpp"

namespace otf::capi {

// Reads `count` records; an element with non-zero bytes beyond this version's struct is
// refused, as a newer option struct would be.
template <class T, std::size_t N>
std::vector<T> read_records(const char* name, const void* base, std::size_t count,
                            std::uint32_t record_size, const T& defaults,
                            const std::array<FieldSpan, N>& fields) {
    check_struct_size(name, record_size, fields);
    if (count > static_cast<std::size_t>(PTRDIFF_MAX) / record_size)
        throw Error(OTF_E_INVALID_ARG, std::string(name) + ": count " + std::to_string(count) +
                                           " is larger than any array can be");
    std::vector<T> out(count, defaults);
    const unsigned char* bytes = static_cast<const unsigned char*>(base);
    for (std::size_t i = 0; i < count; ++i) {
        const unsigned char* element = bytes + i * record_size;
        for (std::size_t b = sizeof(T); b < record_size; ++b)
            if (element[b] != 0)
                throw Error(OTF_E_STRUCT_SIZE, std::string(name) + " " + std::to_string(i) +
                                                   " has non-zero fields unknown to libotforce " +
                                                   OTF_VERSION_STRING);
        std::memcpy(&out[i], element, record_size < sizeof(T) ? record_size : sizeof(T));
        out[i].struct_size = sizeof(T);
    }
    return out;
}

// Writes the records into a caller array of `capacity` elements of `record_size` bytes.
template <class T, std::size_t N>
void write_records(const char* name, void* base, std::size_t capacity, std::uint32_t record_size,
                   const std::vector<T>& records, const std::array<FieldSpan, N>& fields) {
    check_struct_size(name, record_size, fields);
    if (capacity < records.size())
        throw Error(OTF_E_CAPACITY, "out_capacity is " + std::to_string(capacity) + " records; " +
                                        std::to_string(records.size()) + " are needed");
    unsigned char* bytes = static_cast<unsigned char*>(base);
    for (std::size_t i = 0; i < records.size(); ++i)
        write_options(name, reinterpret_cast<T*>(bytes + i * record_size), record_size,
                      records[i], fields);
}

}  // namespace otf::capi

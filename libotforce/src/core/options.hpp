// Reading and writing caller option structs under the struct_size rules of common.h.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "core/error.hpp"

namespace otf {

// Where one field of an option struct lies; the table of a struct lists every field.
struct FieldSpan {
    std::size_t offset;
    std::size_t size;
};

#define OTF_FIELD(Struct, member) \
    ::otf::FieldSpan { offsetof(Struct, member), sizeof(((Struct*)nullptr)->member) }

// A caller's struct_size is readable when it covers struct_size itself and does not end
// inside a field (it ends where an older header's struct ended, or beyond the newest).
template <std::size_t N>
void check_struct_size(const char* struct_name, std::uint32_t struct_size,
                       const std::array<FieldSpan, N>& fields) {
    bool cuts_field = struct_size < sizeof(std::uint32_t);
    for (const FieldSpan& f : fields)
        cuts_field = cuts_field || (f.offset < struct_size && struct_size < f.offset + f.size);
    if (cuts_field)
        throw Error(OTF_E_STRUCT_SIZE, std::string(struct_name) + ".struct_size is " +
                                           std::to_string(struct_size) +
                                           ", which ends inside a field: was it set to sizeof?");
}

// The options to use: `defaults`, overwritten by whatever the caller's struct holds.
// `in` may be NULL (all defaults). A struct from a newer header is accepted only if every
// byte past this version's struct is zero.
template <class T, std::size_t N>
T read_options(const char* struct_name, const T* in, const T& defaults,
               const std::array<FieldSpan, N>& fields) {
    T out = defaults;
    out.struct_size = sizeof(T);
    if (in == nullptr) return out;
    const std::uint32_t size = in->struct_size;
    check_struct_size(struct_name, size, fields);
    const unsigned char* bytes = reinterpret_cast<const unsigned char*>(in);
    for (std::size_t i = sizeof(T); i < size; ++i)
        if (bytes[i] != 0)
            throw Error(OTF_E_STRUCT_SIZE,
                        std::string(struct_name) + " has non-zero fields unknown to libotforce " +
                            OTF_VERSION_STRING + "; use the options of a newer library");
    std::memcpy(&out, in, size < sizeof(T) ? size : sizeof(T));
    out.struct_size = sizeof(T);
    return out;
}

// Writes `value` into the first `size` bytes of *out, zeroing bytes past this version's
// struct, and sets out->struct_size to `size`.
template <class T, std::size_t N>
void write_options(const char* struct_name, T* out, std::uint32_t size, const T& value,
                   const std::array<FieldSpan, N>& fields) {
    check_struct_size(struct_name, size, fields);
    unsigned char* bytes = reinterpret_cast<unsigned char*>(out);
    std::memcpy(bytes, &value, size < sizeof(T) ? size : sizeof(T));
    if (size > sizeof(T)) std::memset(bytes + sizeof(T), 0, size - sizeof(T));
    out->struct_size = size;
}

}  // namespace otf

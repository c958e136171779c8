// libFuzzer target: the serial reply readers every stage and haptic backend builds on
// (drivers/src/serial/ascii.hpp), on arbitrary bytes. A reply is read strictly or refused
// with OTF_E_PROTOCOL; a number read is finite; the printable form of any bytes is
// printable.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/error.hpp"
#include "serial/ascii.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string reply(reinterpret_cast<const char*>(data), size);
    for (unsigned char c : otf::drivers::printable(reply))
        if (c < 0x20 || c > 0x7e) std::abort();
    try {
        otf::drivers::require_ascii(reply, "fuzz");
        for (const std::string& line : otf::drivers::split_lines(reply))
            for (const std::string& field : otf::drivers::split(line, ','))
                try {
                    if (!std::isfinite(otf::drivers::parse_number(field, "fuzz"))) std::abort();
                } catch (const otf::Error& e) {
                    if (e.status() != OTF_E_PROTOCOL) std::abort();
                }
    } catch (const otf::Error& e) {
        if (e.status() != OTF_E_PROTOCOL) std::abort();
    }
    return 0;
}

// libFuzzer target: device URIs through the drivers' public open calls. Schemes that would
// touch real hardware are rewritten to sim:, so the URI parser and the sim backends' option
// parsing see every query string, percent escape and malformed part the fuzzer makes.
#include <cstdint>
#include <cstring>
#include <string>

#include "otforce/drivers.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::string uri(reinterpret_cast<const char*>(data), size);
    if (uri.find('\0') != std::string::npos) return 0;  // C strings end there anyway
    const std::size_t colon = uri.find(':');
    const std::string scheme = colon == std::string::npos ? "" : uri.substr(0, colon);
    for (const char* real : {"jena-nv40", "pi-gcs", "haply2diy", "openhaptics", "file", "opencv"})
        if (scheme == real) uri = "sim" + uri.substr(colon);
    otf_stage* stage = nullptr;
    if (otf_stage_open(&stage, uri.c_str(), nullptr) == OTF_OK) {
        const double target[3] = {1, 2, 3};
        otf_stage_move(nullptr, 0, nullptr, stage, target);
    }
    otf_stage_free(stage);
    otf_haptic* haptic = nullptr;
    if (uri.find("replay") == std::string::npos && otf_haptic_open(&haptic, uri.c_str(), nullptr) == OTF_OK) {
        double p[3], v[3];
        std::int32_t buttons;
        otf_haptic_read(p, v, 1, &buttons, haptic);
    }
    otf_haptic_free(haptic);
    return 0;
}

// libFuzzer target: sphere detection and tracking on arbitrary frames. The first bytes
// choose the size, the pixel format and the refinement (a fit or none); the rest are the
// pixels. Every detection must be finite and lie on the frame.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "otforce/otforce.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 3) return 0;
    const int width = 1 + data[0] % 96, height = 1 + data[1] % 96;
    const bool wide = data[2] & 1;
    const std::size_t bytes = static_cast<std::size_t>(width) * height * (wide ? 2 : 1);
    std::vector<std::uint8_t> frame(bytes, 0);
    for (std::size_t i = 0; i + 3 < size && i < bytes; ++i) frame[i] = data[i + 3];
    otf_vision* vision = nullptr;
    otf_vision_options opts;
    otf_vision_options_init(&opts, sizeof opts);
    opts.min_radius_px = 2;
    opts.max_radius_px = 20;
    opts.refine = data[2] & 2 ? OTF_REFINE_RADIAL : OTF_REFINE_PROFILE;
    if (otf_vision_new(&vision, &opts) != OTF_OK) std::abort();
    size_t count = 0;
    if (otf_vision_detect(&count, vision, frame.data(), width, height, static_cast<size_t>(width) * (wide ? 2 : 1),
                          wide ? OTF_PIXEL_GRAY16 : OTF_PIXEL_GRAY8) == OTF_OK && count > 0) {
        std::vector<otf_sphere> found(count);
        for (otf_sphere& s : found) s.struct_size = sizeof s;
        if (otf_vision_spheres(found.data(), count, vision, sizeof(otf_sphere)) != OTF_OK) std::abort();
        for (const otf_sphere& s : found)
            if (!std::isfinite(s.x_px) || !std::isfinite(s.y_px) || !std::isfinite(s.radius_px) || s.x_px < -0.5 ||
                s.y_px < -0.5 || s.x_px > width - 0.5 || s.y_px > height - 0.5)
                std::abort();
        otf_tracker* tracker = nullptr;
        if (otf_tracker_new(&tracker, nullptr) == OTF_OK) {
            size_t tracks = 0;
            otf_tracker_update(&tracks, tracker, found.data(), count, sizeof(otf_sphere), 1, width / 2.0, height / 2.0);
        }
        otf_tracker_free(tracker);
    }
    otf_vision_free(vision);
    return 0;
}

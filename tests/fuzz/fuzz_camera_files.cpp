// libFuzzer target: the files a camera reads, through the drivers' public calls. The first
// byte chooses a scene file for the sim: camera (the scene JSON reader) or an image for the
// file: camera (OpenCV's decoders); the rest is the file. Every file is read or refused
// with a status; a frame read has the size the camera reported.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "otforce/drivers.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return 0;
    const bool scene = data[0] & 1;
    static const std::string base = "/tmp/otf-fuzz-camera-" + std::to_string(getpid());
    const std::string path = base + (scene ? ".json" : ".png");
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (f == nullptr) return 0;
    std::fwrite(data + 1, 1, size - 1, f);
    std::fclose(f);
    const std::string uri = (scene ? "sim://" : "file://") + path;
    otf_camera* camera = nullptr;
    if (otf_camera_open(&camera, uri.c_str(), nullptr) == OTF_OK) {
        std::int32_t width = 0, height = 0;
        if (otf_camera_frame_size(&width, &height, camera) != OTF_OK || width < 1 || height < 1) std::abort();
        // The sim: camera renders scenes of up to 8192 x 8192 px; keep a run's memory bounded.
        if (static_cast<std::size_t>(width) * static_cast<std::size_t>(height) <= 4u << 20) {
            std::vector<std::uint8_t> pixels(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
            otf_camera_grab(pixels.data(), pixels.size(), nullptr, camera);
        }
    }
    otf_camera_free(camera);
    return 0;
}

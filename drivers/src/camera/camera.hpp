// The camera front: opens a backend by URI, learns the frame size from the first frame,
// and faults the handle on any failure but the end of a recording.
#pragma once

#include <cstdint>
#include <mutex>
#include <optional>
#include <string>

#include "camera/backend.hpp"

namespace otf::drivers {

class Camera {
public:
    Camera(const std::string& uri, double timeout_s);
    int width() const { return width_; }
    int height() const { return height_; }
    // Copies the next frame into out (width * height bytes) and returns its time.
    double grab(std::uint8_t* out);
    int fault() const;

private:
    std::unique_ptr<CameraBackend> backend_;
    std::optional<Frame> first_;  // read at open, handed out by the first grab
    int width_ = 0, height_ = 0;
    mutable std::mutex mutex_;
    int fault_ = 0;
    std::string fault_message_;
};

}  // namespace otf::drivers

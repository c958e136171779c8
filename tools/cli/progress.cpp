#include "cli/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace otf::cli {

Progress::Progress(std::string label, std::size_t total)
    : label_(std::move(label)), total_(total), enabled_(isatty(STDERR_FILENO) == 1) {}

Progress::~Progress() {
    if (enabled_ && last_percent_ >= 0) std::fputs("\n", stderr);
}

void Progress::update(std::size_t done) {
    if (!enabled_ || total_ == 0) return;
    const int percent = static_cast<int>(100 * (done < total_ ? done : total_) / total_);
    if (percent != last_percent_) {
        last_percent_ = percent;
        draw(done);
    }
}

void Progress::draw(std::size_t done) {
    constexpr int width = 30;
    const int filled = last_percent_ * width / 100;
    std::fprintf(stderr, "\r%s [%.*s%*s] %3d%% (%zu/%zu)", label_.c_str(), filled,
                 "##############################", width - filled, "", last_percent_, done,
                 total_);
    std::fflush(stderr);
}

}  // namespace otf::cli

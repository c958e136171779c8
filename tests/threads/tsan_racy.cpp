// Threading bugs on purpose, built only in the tsan preset. tests/CMakeLists.txt runs each
// mode with the project's suppressions (tests/tsan.supp) loaded and asserts that
// ThreadSanitizer reports it: no suppression may hide a race or a lock-order inversion whose
// frames are ours. Every mode first does what the suppressions exist for, so that they match
// in the same process that must still fail.
//
// usage: tsan_racy codecs|handle|parallel|locks|serial
//   codecs    OpenCV's first image encode only: its codec table registers GDAL's drivers,
//             which TSan reports as a lock-order inversion inside GDAL (see tests/tsan.supp)
//   handle    then two threads step one otf_governor, whose header says "one handle per
//             thread": a data race inside libotforce, reached through its C ABI
//   parallel  then a cv::parallel_for_ body of ours that counts into a plain int from two
//             threads, one of them a worker that TBB started: a race that an entry naming
//             OpenCV or TBB would hide
//   locks     then two mutexes of this program taken in both orders: a lock-order inversion
//             in our own code (never a deadlock here: the two orders run one after the other)
//   serial    no bug: exits 1 if cv::parallel_for_ ran a stripe off the calling thread, as it
//             must not with OPENCV_FOR_THREADS_NUM=1 (the tsan preset's, see tests/tsan.supp)
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <thread>
#include <vector>

#include "otforce/governor.h"

namespace {

void encode_an_image() {
    std::vector<unsigned char> png;
    if (!cv::imencode(".png", cv::Mat::zeros(4, 4, CV_8UC1), png) || png.empty()) {
        std::fprintf(stderr, "tsan_racy: OpenCV encoded no PNG\n");
        std::exit(1);
    }
}

void step_one_governor_from_two_threads() {
    otf_governor* governor = nullptr;
    const double start[3] = {10, 10, 10};
    if (otf_governor_new(&governor, start, nullptr) != OTF_OK) std::exit(1);
    auto steps = [governor](double x) {
        for (int i = 0; i < 2000; ++i) {
            const double target[3] = {x, 10, 10};
            double stage[3];
            std::uint32_t flags = 0;
            otf_governor_step(stage, &flags, governor, target, 0.001);
        }
    };
    std::thread a(steps, 20.0), b(steps, 0.0);
    a.join();
    b.join();
    otf_governor_free(governor);
}

// Each stripe waits (at most 2 s) until another thread has entered one, so the two stripes
// run on two threads at once; then both add to the count without synchronising.
class CountIntoPlainInt : public cv::ParallelLoopBody {
public:
    CountIntoPlainInt(int* count, std::atomic<int>* entered) : count_(count), entered_(entered) {}
    void operator()(const cv::Range& stripes) const override {
        entered_->fetch_add(1);
        const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(2);
        while (entered_->load() < 2 && std::chrono::steady_clock::now() < give_up) std::this_thread::yield();
        for (int s = stripes.start; s < stripes.end; ++s) add_to_the_shared_count();
    }

private:
    // Not inlined: inlined, the compiler folded the loop into one read here and one write
    // in operator(), and a report that named only the write (1 run in 6) lacked this name.
    __attribute__((noinline)) void add_to_the_shared_count() const {
        for (int i = 0; i < 1000; ++i) ++*count_;
    }
    int* count_;
    std::atomic<int>* entered_;
};

void count_from_two_opencv_threads() {
    int count = 0;
    std::atomic<int> entered{0};
    cv::setNumThreads(2);
    cv::parallel_for_(cv::Range(0, 2), CountIntoPlainInt(&count, &entered), 2);
    if (entered.load() < 2) {
        std::fprintf(stderr, "tsan_racy: cv::parallel_for_ ran both stripes on one thread (%d threads)\n",
                     cv::getNumThreads());
        std::exit(3);
    }
}

void require_opencv_on_the_caller() {
    const std::thread::id caller = std::this_thread::get_id();
    std::atomic<int> elsewhere{0};
    cv::parallel_for_(cv::Range(0, 64), [&](const cv::Range&) {
        if (std::this_thread::get_id() != caller) ++elsewhere;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }, 64);
    if (elsewhere.load() != 0) {
        std::fprintf(stderr, "tsan_racy: cv::parallel_for_ ran %d stripes on other threads\n", elsewhere.load());
        std::exit(1);
    }
}

std::mutex first_mutex, second_mutex;

void take_first_then_second() {
    std::lock_guard<std::mutex> a(first_mutex);
    std::lock_guard<std::mutex> b(second_mutex);
}

void take_second_then_first() {
    std::lock_guard<std::mutex> b(second_mutex);
    std::lock_guard<std::mutex> a(first_mutex);
}

void take_two_mutexes_in_both_orders() {
    std::thread(take_first_then_second).join();
    std::thread(take_second_then_first).join();
}

}  // namespace

int main(int argc, char** argv) {
    const char* mode = argc == 2 ? argv[1] : "";
    if (std::strcmp(mode, "codecs") != 0 && std::strcmp(mode, "handle") != 0 &&
        std::strcmp(mode, "parallel") != 0 && std::strcmp(mode, "locks") != 0 &&
        std::strcmp(mode, "serial") != 0) {
        std::fprintf(stderr, "usage: tsan_racy codecs|handle|parallel|locks|serial\n");
        return 2;
    }
    encode_an_image();
    if (std::strcmp(mode, "handle") == 0) step_one_governor_from_two_threads();
    if (std::strcmp(mode, "parallel") == 0) count_from_two_opencv_threads();
    if (std::strcmp(mode, "locks") == 0) take_two_mutexes_in_both_orders();
    if (std::strcmp(mode, "serial") == 0) require_opencv_on_the_caller();
    return 0;
}

// Compiled into libotforce in the tsan preset only (CMakeLists.txt): OpenCV's parallel loops
// run on the calling thread. OpenCV hands its loops to TBB, which is not instrumented, so
// ThreadSanitizer never sees TBB's synchronisation and reports every buffer that a TBB worker
// allocates and a caller later frees as a race (see tests/tsan.supp). No code of ours runs
// in an OpenCV loop body, so this hides none of our accesses: OpenCV's intercepted copies of
// our buffers happen on the calling thread instead. OPENCV_FOR_THREADS_NUM=1 does not do
// this (OpenCV 4.6's TBB loops still used the workers); threads.tsan_opencv_runs_on_the_caller
// checks that this does.
#include <opencv2/core/utility.hpp>

namespace {

const bool opencv_serial = (cv::setNumThreads(1), true);

}  // namespace

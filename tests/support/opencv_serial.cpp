// Linked into the tsan build's test executables only (tests/CMakeLists.txt).
// Debian's OpenCV runs cv::parallel_for_ on TBB, which is not built with
// ThreadSanitizer: TSan cannot see TBB's synchronisation and reports every
// parallel loop as a race. Run OpenCV's loops on the calling thread instead,
// so what TSan checks is our own threads: the HTTP lanes and streams, the
// sequencer, the lamp guard's timer, the image writer, the event bus.

#include <opencv2/core/utility.hpp>

namespace {

const bool kOpenCvSerial = [] {
  cv::setNumThreads(0);
  return true;
}();

}  // namespace

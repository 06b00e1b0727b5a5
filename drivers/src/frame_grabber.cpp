#include "horizon/drivers/frame_grabber.hpp"

#include <algorithm>
#include <opencv2/core.hpp>
#include <string>

#include "horizon/drivers/hardware_fault.hpp"

namespace horizon::drivers {

namespace {

Frame first_fresh_frame(Camera& camera, const GrabRequest& request, int& dropped) {
  for (int stale = 0;; ++stale) {
    Frame frame = camera.capture(request.frame_timeout);
    if (frame.metadata.timestamp >= request.not_before) {
      return frame;
    }
    ++dropped;
    if (stale >= request.max_stale_frames) {
      throw HardwareFault(FaultCode::FrameTimeout,
                          "the camera sent only frames taken before the lamp settled (" +
                              std::to_string(dropped) +
                              " in a row); check that its clock and timestamps work");
    }
  }
}

void check_same_size(const Frame& first, const Frame& next) {
  if (next.image.size() != first.image.size() || next.image.type() != first.image.type()) {
    throw HardwareFault(FaultCode::IoError,
                        "the camera changed its image size between frames of one capture");
  }
}

}  // namespace

GrabbedImage grab_settled(Camera& camera, const GrabRequest& request) {
  GrabbedImage out;
  Frame first = first_fresh_frame(camera, request, out.frames_dropped);
  for (int i = 0; i < request.extra_frames_to_discard; ++i) {
    first = camera.capture(request.frame_timeout);
    ++out.frames_dropped;
  }
  const int count = std::max(1, request.frames_to_average);
  out.frames_averaged = 1;
  if (count == 1) {
    out.frame = std::move(first);
    return out;
  }
  // Sums in doubles stay exact for any frame count a bench would use.
  cv::Mat sum;
  first.image.convertTo(sum, CV_64F);
  FrameMetadata metadata = first.metadata;
  for (int i = 1; i < count; ++i) {
    const Frame next = camera.capture(request.frame_timeout);
    check_same_size(first, next);
    cv::add(sum, next.image, sum, cv::noArray(), CV_64F);
    metadata.saturated_pixels = std::max(metadata.saturated_pixels, next.metadata.saturated_pixels);
    metadata.sequence = next.metadata.sequence;
    ++out.frames_averaged;
  }
  sum.convertTo(out.frame.image, CV_16U, 1.0 / count);  // rounds to nearest
  out.frame.metadata = metadata;
  return out;
}

}  // namespace horizon::drivers

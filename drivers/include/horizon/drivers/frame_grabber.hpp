#pragma once

// Taking one usable image from a camera after a lamp change, the same for every
// backend: frames whose exposure began before the lamp settled show the old
// lamp state and are dropped, then a configured number of extra frames (for
// cameras whose timestamps are coarse), then K frames are averaged.

#include <chrono>

#include "horizon/drivers/camera.hpp"

namespace horizon::drivers {

struct GrabRequest {
  // Lamp switch + settle time: a frame whose exposure started earlier is stale.
  std::chrono::steady_clock::time_point not_before{};
  int extra_frames_to_discard = 0;
  int frames_to_average = 1;
  std::chrono::milliseconds frame_timeout{2000};  // for each frame
  int max_stale_frames = 64;  // a camera that keeps sending old frames is a fault
};

struct GrabbedImage {
  Frame frame;  // CV_16UC1, the rounded mean of the averaged frames
  int frames_dropped = 0;
  int frames_averaged = 0;
};

// Throws HardwareFault from the camera, and FrameTimeout when more than
// max_stale_frames frames in a row predate not_before.
GrabbedImage grab_settled(Camera& camera, const GrabRequest& request);

}  // namespace horizon::drivers

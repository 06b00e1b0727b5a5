#pragma once

// The pinhole camera of the bench: at (0, 0, height) looking straight down,
// image right = +x (East), image top = +y (North), optionally turned a little
// about its pinhole (a real dome's camera is never exactly level). Pixel
// centres follow OpenCV: pixel (col, row) is centred at (col, row).

#include <opencv2/core.hpp>

namespace horizon::sim {

struct PinholeCamera {
  int width = 1600;
  int height = 1200;
  double height_mm = 600.0;  // above the target plane's origin
  double fov_deg = 40.0;     // horizontal field of view
  // Turn about the pinhole: R = R_y(tilt[1]) R_x(tilt[0]), each counter-clockwise
  // about the world axis (a positive x tilt makes the camera look a little north).
  cv::Vec2d tilt_deg{0.0, 0.0};

  bool tilted() const { return tilt_deg[0] != 0.0 || tilt_deg[1] != 0.0; }
  // The camera frame's axes in the world (identity when level).
  cv::Matx33d rotation() const;

  double focal_px() const;
  cv::Point2d principal_point() const;
  // Unnormalised direction of the ray through a pixel, world frame (z component -1).
  cv::Vec3d ray(double col, double row) const;
  cv::Point3d center() const { return {0.0, 0.0, height_mm}; }
  // Size of one pixel on the plane z (mm).
  double pixel_mm(double z_mm = 0.0) const;
  // Exact pixel -> world-mm homography of the plane z = 0 ((col,row,1) -> (x,y,w)).
  cv::Matx33d homography_px_to_mm() const;
  // The area of the plane z seen by the camera (x, y = lower-left corner; tilted:
  // the bounding box of the seen quadrilateral).
  cv::Rect2d footprint_mm(double z_mm = 0.0) const;
  // Where a world point appears in the image.
  cv::Point2d project(const cv::Point3d& world_mm) const;
};

// The camera's view scaled to another resolution (same geometry, other pixel count).
PinholeCamera with_size(PinholeCamera camera, int width, int height);

}  // namespace horizon::sim

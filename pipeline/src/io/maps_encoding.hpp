#pragma once

// The 16-bit encodings of the maps folder (DESIGN.md "Formats"). Encoding
// clamps to the representable range; decoding is exact up to quantisation.

#include <opencv2/core.hpp>

namespace horizon::pipeline::io_detail {

// CV_32FC1 degrees <-> CV_16UC1, value = round(elevation / 90 * 65535).
cv::Mat encode_elevation(const cv::Mat& elevation_deg);
cv::Mat decode_elevation(const cv::Mat& stored);

// CV_32FC3 (n_x, n_y, n_z) <-> CV_16UC3 in OpenCV's BGR order, so that the
// PNG's R, G, B channels hold n_x, n_y, n_z; value = (n + 1) / 2 * 65535.
cv::Mat encode_normals(const cv::Mat& normals);
cv::Mat decode_normals(const cv::Mat& stored_bgr);

// CV_32FC1 <-> CV_16UC1, value = albedo / scale * 65535.
cv::Mat encode_albedo(const cv::Mat& albedo, double scale);
cv::Mat decode_albedo(const cv::Mat& stored, double scale);

}  // namespace horizon::pipeline::io_detail

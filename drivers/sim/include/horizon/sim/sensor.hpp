#pragma once

// The camera's sensor and output: scene radiance -> exposure -> electrons with
// shot and read noise -> gain -> black level -> saturation -> response curve
// -> quantisation (-> JPEG compression), delivered as CV_16UC1 with 65535 =
// full scale.

#include <cstdint>
#include <opencv2/core.hpp>

namespace horizon::sim {

enum class ResponseCurve { Linear, Srgb, Gamma };

struct Exposure {
  double exposure_us = 20000.0;
  double gain = 1.0;
};

struct SensorParams {
  // Fraction of full scale reached by radiance 1 at the reference exposure and
  // gain 1 (a white plane facing a lamp of intensity 1 from 700 mm).
  double sensitivity = 0.55;
  double reference_exposure_us = 20000.0;
  double full_well_electrons = 12000.0;  // charge at full scale, gain 1
  bool shot_noise = false;
  double read_noise_electrons = 0.0;  // RMS, input-referred
  int bit_depth = 16;                 // 8, 10, 12 or 16
  ResponseCurve response = ResponseCurve::Linear;
  double gamma = 2.2;        // when response == Gamma: output = linear^(1/gamma)
  double black_level = 0.0;  // pedestal in linear output units (fraction of full scale)
  // Fixed-pattern noise, the same in every frame of one sensor: pixel response
  // non-uniformity (relative RMS gain spread) and dark signal non-uniformity
  // (RMS offset in electrons). The reference correction and the dark frame
  // remove them, as on a real bench.
  double prnu = 0.0;
  double dsnu_electrons = 0.0;
  std::uint64_t pattern_seed = 1;  // which sensor: not the noise seed
  // 1..100: the camera delivers JPEG at this quality (OpenCV's baseline
  // encoder: 8x8 DCT blocks, quantisation), so bit_depth must be 8 and the
  // response is usually sRGB; 0: raw codes.
  int jpeg_quality = 0;
};

enum class NoisePreset { None, Realistic };

// None: noise-free, 16 bit. Realistic: shot noise, 4 e- read noise, 0.5 % PRNU,
// 2 e- DSNU, 12 bit.
SensorParams sensor_preset(NoisePreset preset);

struct ExposedFrame {
  cv::Mat image;  // CV_16UC1
  int saturated_pixels = 0;
};

// Turns a radiance image (CV_32FC1, relative units) into a frame. The noise is
// a pure function of (noise_seed, noise_stream, row), whatever the thread split.
ExposedFrame expose(const cv::Mat& radiance, const Exposure& exposure, const SensorParams& sensor,
                    std::uint64_t noise_seed, std::uint64_t noise_stream);

// Encoding and decoding of the response curve on [0, 1].
double encode_response(double linear, const SensorParams& sensor);
double decode_response(double encoded, const SensorParams& sensor);

// A 64-bit mix of several values (splitmix64), used for seeds.
std::uint64_t mix_seed(std::uint64_t a, std::uint64_t b);

}  // namespace horizon::sim

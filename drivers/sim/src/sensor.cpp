#include "horizon/sim/sensor.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <vector>

namespace horizon::sim {

namespace {

// The per-pixel model of one frame, with everything that does not vary per pixel.
struct PixelModel {
  SensorParams sensor;
  double gain;
  double signal_per_radiance;  // fraction of full scale per unit radiance
  double max_code;
};

// A fixed value in [-sqrt(3), sqrt(3)] (unit variance) per pixel and pattern.
double pattern_at(std::uint64_t seed, int row, int col) {
  const std::uint64_t bits =
      mix_seed(seed, (static_cast<std::uint64_t>(row) << 32) | static_cast<std::uint32_t>(col));
  const double unit = static_cast<double>(bits >> 11) / static_cast<double>(1ULL << 53);
  return (2.0 * unit - 1.0) * std::sqrt(3.0);
}

// Charge in electrons with fixed-pattern, shot and read noise, back in fractions
// of full scale.
double add_noise(double signal, const SensorParams& sensor, cv::RNG& rng, int row, int col) {
  double electrons = signal * sensor.full_well_electrons;
  if (sensor.prnu > 0.0) {
    electrons *= 1.0 + sensor.prnu * pattern_at(sensor.pattern_seed, row, col);
  }
  if (sensor.dsnu_electrons > 0.0) {
    electrons += sensor.dsnu_electrons * pattern_at(sensor.pattern_seed + 1, row, col);
  }
  double noisy = electrons;
  if (sensor.shot_noise && electrons > 0.0) {
    // Gaussian with Poisson variance: counts here are in the hundreds or more.
    noisy += rng.gaussian(std::sqrt(electrons));
  }
  if (sensor.read_noise_electrons > 0.0) {
    noisy += rng.gaussian(sensor.read_noise_electrons);
  }
  return noisy / sensor.full_well_electrons;
}

void check(const SensorParams& sensor) {
  const int b = sensor.bit_depth;
  if (b != 8 && b != 10 && b != 12 && b != 16) {
    throw std::invalid_argument("sensor bit depth must be 8, 10, 12 or 16, got " +
                                std::to_string(b));
  }
  if (sensor.jpeg_quality < 0 || sensor.jpeg_quality > 100) {
    throw std::invalid_argument("JPEG quality must be 0 (off) to 100, got " +
                                std::to_string(sensor.jpeg_quality));
  }
  if (sensor.jpeg_quality > 0 && b != 8) {
    throw std::invalid_argument("a JPEG camera delivers 8 bits, but the sensor's bit depth is " +
                                std::to_string(b));
  }
}

// The 8-bit codes (stored x 257) through a JPEG encoder and decoder and back.
cv::Mat through_jpeg(const cv::Mat& frame, int quality) {
  cv::Mat codes;
  frame.convertTo(codes, CV_8UC1, 1.0 / 257.0);
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(".jpg", codes, bytes, {cv::IMWRITE_JPEG_QUALITY, quality})) {
    throw std::runtime_error("the JPEG encoder failed");
  }
  const cv::Mat decoded = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
  cv::Mat out;
  decoded.convertTo(out, CV_16UC1, 257.0);
  return out;
}

}  // namespace

namespace {

// One row through the sensor chain; returns how many of its pixels saturated.
int expose_row(const float* radiance, std::uint16_t* out, int row, int cols,
               const PixelModel& model, cv::RNG& rng) {
  const SensorParams& sensor = model.sensor;
  int saturated = 0;
  for (int col = 0; col < cols; ++col) {
    const double signal = radiance[col] * model.signal_per_radiance;
    const double linear =
        add_noise(signal, sensor, rng, row, col) * model.gain + sensor.black_level;
    const double code = std::round(encode_response(linear, sensor) * model.max_code);
    saturated += code >= model.max_code ? 1 : 0;
    out[col] = static_cast<std::uint16_t>(std::lround(code / model.max_code * 65535.0));
  }
  return saturated;
}

}  // namespace

std::uint64_t mix_seed(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a + 0x9e3779b97f4a7c15ULL * (b + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

SensorParams sensor_preset(NoisePreset preset) {
  SensorParams sensor;
  if (preset == NoisePreset::Realistic) {
    sensor.shot_noise = true;
    sensor.read_noise_electrons = 4.0;
    sensor.prnu = 0.005;
    sensor.dsnu_electrons = 2.0;
    sensor.bit_depth = 12;
  }
  return sensor;
}

double encode_response(double linear, const SensorParams& sensor) {
  linear = std::clamp(linear, 0.0, 1.0);
  switch (sensor.response) {
    case ResponseCurve::Linear:
      return linear;
    case ResponseCurve::Srgb:
      return linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
    case ResponseCurve::Gamma:
      return std::pow(linear, 1.0 / sensor.gamma);
  }
  return linear;
}

double decode_response(double encoded, const SensorParams& sensor) {
  encoded = std::clamp(encoded, 0.0, 1.0);
  switch (sensor.response) {
    case ResponseCurve::Linear:
      return encoded;
    case ResponseCurve::Srgb:
      return encoded <= 0.04045 ? encoded / 12.92 : std::pow((encoded + 0.055) / 1.055, 2.4);
    case ResponseCurve::Gamma:
      return std::pow(encoded, sensor.gamma);
  }
  return encoded;
}

ExposedFrame expose(const cv::Mat& radiance, const Exposure& exposure, const SensorParams& sensor,
                    std::uint64_t noise_seed, std::uint64_t noise_stream) {
  CV_Assert(radiance.type() == CV_32FC1);
  check(sensor);
  const PixelModel model{sensor, exposure.gain,
                         sensor.sensitivity * exposure.exposure_us / sensor.reference_exposure_us,
                         static_cast<double>((1 << sensor.bit_depth) - 1)};
  ExposedFrame frame{cv::Mat(radiance.size(), CV_16UC1), 0};
  std::atomic<int> saturated{0};
  const std::uint64_t stream_seed = mix_seed(noise_seed, noise_stream);
  cv::parallel_for_(cv::Range(0, radiance.rows), [&](const cv::Range& rows) {
    int rows_saturated = 0;
    for (int row = rows.start; row < rows.end; ++row) {
      cv::RNG rng(mix_seed(stream_seed, static_cast<std::uint64_t>(row)));
      rows_saturated += expose_row(radiance.ptr<float>(row), frame.image.ptr<std::uint16_t>(row),
                                   row, radiance.cols, model, rng);
    }
    saturated += rows_saturated;
  });
  frame.saturated_pixels = saturated.load();
  if (sensor.jpeg_quality > 0) {
    frame.image = through_jpeg(frame.image, sensor.jpeg_quality);
  }
  return frame;
}

}  // namespace horizon::sim

#include <array>
#include <cmath>
#include <string_view>

#include "object_reader.hpp"
#include "sections.hpp"

namespace horizon::config {
namespace {

constexpr std::array<std::string_view, 3> kCameraBackends{"sim", "v4l2", "libcamera"};
constexpr std::array<std::string_view, 4> kPixelFormats{"YUYV", "GREY", "Y16", "MJPG"};
constexpr std::array<std::string_view, 2> kNoiseLevels{"none", "realistic"};

NoiseLevel noise_level(const std::string& name) {
  return name == "none" ? NoiseLevel::None : NoiseLevel::Realistic;
}

// A fixed-size array of numbers, each element's problem reported at its index.
template <std::size_t N>
void read_numbers(ObjectReader& in, std::string_view key, std::array<double, N>& out,
                  Issues& issues) {
  const Json* value = in.child(key);
  if (value == nullptr)
    return;
  const std::string path = in.path_of(key);
  if (!value->is_array() || value->size() != N) {
    issues.add(path, "expected an array of " + std::to_string(N) + " numbers, got " +
                         describe_kind(*value));
    return;
  }
  for (std::size_t i = 0; i < N; ++i)
    read_value((*value)[i], index_path(path, i), issues, out[i]);
}

SimLampBeam read_lamp_beam(const Json& block, const std::string& path, Issues& issues) {
  SimLampBeam beam;
  ObjectReader in(block, path, issues);
  in.optional("angle_deg", beam.angle_deg, strictly_between(0, 180));
  in.optional("edge_deg", beam.edge_deg, at_least(0));
  read_numbers(in, "aim_mm", beam.aim_mm, issues);
  in.optional("aim_spread_mm", beam.aim_spread_mm, at_least(0));
  in.reject_unknown_keys();
  return beam;
}

SimCamera read_sim_camera(const Json* block, const std::string& path, Issues& issues) {
  SimCamera sim;
  if (block == nullptr)
    return sim;
  ObjectReader in(*block, path, issues);
  in.optional("scene", sim.scene, non_empty());
  in.optional("width", sim.width, above(0));
  in.optional("height", sim.height, above(0));
  in.optional("camera_height_mm", sim.camera_height_mm, above(0));
  in.optional("fov_deg", sim.fov_deg, strictly_between(0, 180));
  in.optional("bit_depth", sim.bit_depth, one_of_numbers({8, 10, 12, 16}));
  std::string noise;
  if (in.optional("noise", noise, one_of(kNoiseLevels, "noise level")))
    sim.noise = noise_level(noise);
  in.optional("seed", sim.seed);
  in.optional("lamp_imbalance", sim.lamp_imbalance, at_least(0));
  in.optional("stray_light", sim.stray_light, at_least(0));
  in.optional("latency_ms", sim.latency_ms, at_least(0));
  read_numbers(in, "tilt_deg", sim.tilt_deg, issues);
  for (std::size_t i = 0; i < 2; ++i) {
    if (std::abs(sim.tilt_deg[i]) > 10.0)
      issues.add(index_path(in.path_of("tilt_deg"), i),
                 "must be between -10 and 10 degrees (a slightly tilted camera), got " +
                     format_number(sim.tilt_deg[i]));
  }
  in.optional("jpeg_quality", sim.jpeg_quality, between(0, 100));
  if (const Json* beam = in.child("lamp_beam"))
    sim.lamp_beam = read_lamp_beam(*beam, in.path_of("lamp_beam"), issues);
  in.reject_unknown_keys();
  return sim;
}

V4l2Camera read_v4l2_camera(const Json& block, const std::string& path, Issues& issues) {
  V4l2Camera v4l2;
  ObjectReader in(block, path, issues);
  in.optional("device", v4l2.device, non_empty());
  in.required("width", v4l2.width, above(0));
  in.required("height", v4l2.height, above(0));
  in.optional("pixel_format", v4l2.pixel_format, one_of(kPixelFormats, "pixel format"));
  in.optional("frames_to_discard", v4l2.frames_to_discard, at_least(0));
  in.reject_unknown_keys();
  return v4l2;
}

LibcameraCamera read_libcamera_camera(const Json& block, const std::string& path, Issues& issues) {
  LibcameraCamera libcamera;
  ObjectReader in(block, path, issues);
  in.optional("camera_id", libcamera.camera_id);
  in.required("width", libcamera.width, above(0));
  in.required("height", libcamera.height, above(0));
  in.reject_unknown_keys();
  return libcamera;
}

// Real cameras have no sensible default size (the maps live on the camera's
// pixel grid), so their blocks are required; the simulator's is not.
CameraConfig::Params read_camera_params(const BackendChoice& choice, Issues& issues) {
  if (choice.name == "sim")
    return read_sim_camera(choice.block, choice.block_path, issues);
  if (choice.block == nullptr) {
    issues.add(choice.block_path, "missing required key");
    return SimCamera{};
  }
  if (choice.name == "v4l2")
    return read_v4l2_camera(*choice.block, choice.block_path, issues);
  return read_libcamera_camera(*choice.block, choice.block_path, issues);
}

}  // namespace

Response read_response(const Json& value, const std::string& path, Issues& issues) {
  const std::string accepted = R"("linear", "srgb" or {"gamma": 2.2})";
  if (value.is_string()) {
    const auto name = value.get<std::string>();
    if (name == "linear")
      return {ResponseKind::Linear, 1.0};
    if (name == "srgb")
      return {ResponseKind::Srgb, 1.0};
    issues.add(path, "unknown response " + in_quotes(name) + " (expected " + accepted + ")");
    return {};
  }
  if (!value.is_object()) {
    issues.add(path, "expected " + accepted + ", got " + describe_kind(value));
    return {};
  }
  Response response{ResponseKind::Gamma, 1.0};
  ObjectReader in(value, path, issues);
  in.required("gamma", response.gamma, above(0));
  in.reject_unknown_keys();
  return response;
}

CameraConfig read_camera(const Json& value, const std::string& path, Issues& issues) {
  CameraConfig camera;
  ObjectReader in(value, path, issues);
  const BackendChoice choice = read_backend(in, kCameraBackends, kCameraBackends);
  camera.backend = choice.name;
  in.optional("exposure_us", camera.exposure_us, above(0));
  in.optional("gain", camera.gain, above(0));
  in.optional("frames_to_average", camera.frames_to_average, at_least(1));
  if (const Json* response = in.child("response"))
    camera.response = read_response(*response, in.path_of("response"), issues);
  in.optional("black_level", camera.black_level, at_least_and_below(0, 1));
  if (!choice.name.empty())
    camera.params = read_camera_params(choice, issues);
  in.reject_unknown_keys();
  return camera;
}

}  // namespace horizon::config

// `horizon relight MAPS (--azimuth DEG --elevation DEG | --position X,Y,Z) -o OUT.png`:
// renders a maps folder under a new light (docs/pipeline.md, stage 8). The
// image is 16-bit, scaled so that a white surface (albedo 1) lit head-on is at
// 0.8 of full scale, leaving headroom for brighter albedos; --mask writes the
// cast-shadow mask (8-bit, 0 or 255) instead.

#include "horizon/pipeline/relight.hpp"

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "horizon/pipeline/io/atomic_file.hpp"
#include "horizon/pipeline/io/format_error.hpp"
#include "horizon/pipeline/io/maps.hpp"
#include "output_path.hpp"

namespace horizon::cli {
namespace {

namespace fs = std::filesystem;

struct RelightOptions {
  fs::path maps;
  std::optional<double> azimuth_deg;
  std::optional<double> elevation_deg;
  std::string position;  // "X,Y,Z" in mm; empty: a directional light
  double soft_edge_deg = 0.0;
  double ambient = 0.0;
  bool mask = false;
  fs::path out;
  bool force = false;
};

std::optional<cv::Vec3d> parse_position(const std::string& text) {
  std::istringstream in(text);
  cv::Vec3d p;
  char comma1 = 0;
  char comma2 = 0;
  if (!(in >> p[0] >> comma1 >> p[1] >> comma2 >> p[2]) || comma1 != ',' || comma2 != ',') {
    return std::nullopt;
  }
  in >> std::ws;
  if (!in.eof() || !std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
    return std::nullopt;
  }
  return p;
}

std::string check_position(const std::string& text) {
  const std::optional<cv::Vec3d> p = parse_position(text);
  if (!p) {
    return "expected X,Y,Z in mm (world frame), e.g. 0,495,495, got '" + text + "'";
  }
  if ((*p)[2] <= 0.0) {
    return "the light must be above the target plane (Z > 0 mm), got '" + text + "'";
  }
  return "";
}

std::string check_azimuth(const std::string& text) {
  double value = 0.0;
  std::istringstream in(text);
  if (!(in >> value) || !std::isfinite(value)) {
    return "expected a compass bearing in degrees, got '" + text + "'";
  }
  return "";
}

std::string check_elevation(const std::string& text) {
  double value = 0.0;
  std::istringstream in(text);
  if (!(in >> value) || !(value > 0.0 && value <= 90.0)) {
    return "expected an elevation above 0 and at most 90 degrees, got '" + text + "'";
  }
  return "";
}

// Runs at the end of parsing, so a missing light is a command-line error (exit 2).
void require_a_light(const RelightOptions& options) {
  if (options.position.empty() && !(options.azimuth_deg && options.elevation_deg)) {
    throw CLI::ValidationError("light",
                               "give a directional light with --azimuth and --elevation, "
                               "or a positional one with --position X,Y,Z");
  }
  if (options.out.extension() != ".png") {
    throw CLI::ValidationError("--out", "the output is a PNG image; name it *.png");
  }
}

pipeline::RelightLight light_of(const RelightOptions& options) {
  pipeline::RelightLight light;
  if (!options.position.empty()) {
    light.kind = pipeline::RelightLight::Kind::positional;
    light.position_mm = *parse_position(options.position);
  } else {
    light.kind = pipeline::RelightLight::Kind::directional;
    light.azimuth_deg = *options.azimuth_deg;
    light.elevation_deg = *options.elevation_deg;
  }
  return light;
}

std::vector<unsigned char> encode(const pipeline::RelitImage& image, bool mask) {
  const cv::Mat stored = mask ? image.cast_shadow : pipeline::relit_to_16bit(image.radiance);
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".png", stored, bytes)) {
    throw std::runtime_error("could not encode the image as PNG");
  }
  return bytes;
}

int run_relight(const RelightOptions& options) {
  if (!may_write_output("relight", options.out, "--out", options.force))
    return kExitFailure;
  pipeline::Maps maps;
  try {
    maps = pipeline::read_maps(options.maps);
  } catch (const pipeline::FormatError& error) {
    std::cerr << options.maps.string() << ": not a sound maps folder\n" << error.what() << "\n";
    return kExitFailure;
  }
  const pipeline::RelightParams params{options.soft_edge_deg, options.ambient};
  pipeline::RelitImage image;
  try {
    image = pipeline::relight(maps, light_of(options), params);
  } catch (const std::invalid_argument& error) {
    std::cerr << options.maps.string() << ": " << error.what() << "\n";
    return kExitFailure;
  }
  pipeline::write_file_atomically(options.out, encode(image, options.mask));
  const double cast = 100.0 * cv::countNonZero(image.cast_shadow) / image.cast_shadow.total();
  std::cout << (options.mask ? "cast-shadow mask" : "relit image") << " written to "
            << options.out.string() << " (" << maps.width << "x" << maps.height << " px, "
            << (options.mask ? "8" : "16") << "-bit); " << std::fixed << std::setprecision(1)
            << cast << " % of the pixels in cast shadow\n";
  return kExitOk;
}

}  // namespace

void add_relight_command(CLI::App& app, Action& run) {
  auto options = std::make_shared<RelightOptions>();
  CLI::App* command = app.add_subcommand(
      "relight",
      "Render a maps folder under a directional or positional light, with the cast shadows its "
      "horizon maps predict, as a 16-bit PNG (albedo 1 lit head-on at 0.8 of full scale)");
  command->add_option("MAPS", options->maps, "maps folder (horizon-maps/1) with horizon maps")
      ->required()
      ->check(CLI::ExistingDirectory);
  CLI::Option* azimuth =
      command
          ->add_option("--azimuth", options->azimuth_deg,
                       "directional light: compass bearing toward the light, degrees (N 0, E 90)")
          ->check(check_azimuth);
  CLI::Option* elevation =
      command
          ->add_option("--elevation", options->elevation_deg,
                       "directional light: degrees above the target plane, in (0, 90]")
          ->check(check_elevation);
  CLI::Option* position =
      command
          ->add_option("--position", options->position,
                       "positional light: X,Y,Z in mm, world frame (x East, y North, z up)")
          ->check(check_position);
  azimuth->needs(elevation);
  elevation->needs(azimuth);
  position->excludes(azimuth)->excludes(elevation);
  command
      ->add_option("--soft-edge", options->soft_edge_deg,
                   "width in degrees of a linear ramp from shadow to light around the horizon "
                   "(default 0: hard edges)")
      ->check(CLI::NonNegativeNumber);
  command
      ->add_option("--ambient", options->ambient,
                   "light added everywhere, as a fraction of the albedo (default 0)")
      ->check(CLI::NonNegativeNumber);
  command->add_flag("--mask", options->mask,
                    "write the cast-shadow mask (8-bit, 255 in cast shadow) instead of the image");
  command->add_option("--out,-o", options->out, "PNG file to write (must not exist)")->required();
  command->add_flag("--force", options->force, "replace --out if it exists");
  command->callback([&run, options] {
    require_a_light(*options);
    run = [options] { return run_relight(*options); };
  });
}

}  // namespace horizon::cli

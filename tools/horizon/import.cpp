// `horizon import IMAGES_DIR --lights FILE --out SESSION ...`: an existing
// dome capture (images and a relight .lp or .dome light file) made into a
// session folder (docs/formats.md, "Importing a dome capture").

#include "horizon/pipeline/io/import.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "horizon/pipeline/geometry.hpp"
#include "output_path.hpp"

namespace horizon::cli {
namespace {

namespace fs = std::filesystem;

struct ImportOptions {
  fs::path images;
  fs::path lights;
  fs::path out;
  std::string pick = "compass";
  double distance_mm = pipeline::kDirectionalDistanceMm;
  fs::path white;
  std::optional<double> mm_per_px;
  fs::path checkerboard;
  std::string inner_corners;
  std::optional<double> square_mm;
  std::string response;
};

std::optional<int> parse_int(std::string_view text) {
  int value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size())
    return std::nullopt;
  return value;
}

// "9x6" (also "9X6"): inner corners along a row, then down a column.
std::optional<std::pair<int, int>> parse_corners(const std::string& text) {
  const auto x = text.find_first_of("xX");
  if (x == std::string::npos)
    return std::nullopt;
  const auto cols = parse_int(std::string_view(text).substr(0, x));
  const auto rows = parse_int(std::string_view(text).substr(x + 1));
  if (!cols || !rows || *cols < 2 || *rows < 2 || *cols > 10000 || *rows > 10000)
    return std::nullopt;
  return std::make_pair(*cols, *rows);
}

// "srgb", "linear" or "gamma:G" with G > 0.
std::optional<pipeline::CameraResponse> parse_response(const std::string& text) {
  using pipeline::Response;
  if (text == "srgb")
    return pipeline::CameraResponse{Response::Srgb, 1.0};
  if (text == "linear")
    return pipeline::CameraResponse{Response::Linear, 1.0};
  if (!text.starts_with("gamma:"))
    return std::nullopt;
  double gamma = 0.0;
  const std::string value = text.substr(6);
  const auto [end, error] = std::from_chars(value.data(), value.data() + value.size(), gamma);
  if (error != std::errc() || end != value.data() + value.size() || !(gamma > 0) ||
      !std::isfinite(gamma))
    return std::nullopt;
  return pipeline::CameraResponse{Response::Gamma, gamma};
}

// Everything the command line alone can get wrong: a CLI::ValidationError,
// which main() turns into exit status 2.
pipeline::ImportRequest to_request(const ImportOptions& options) {
  pipeline::ImportRequest request;
  request.images_dir = options.images;
  request.light_file = options.lights;
  // "out/" names the folder "out", not "".
  request.out = options.out.has_filename() ? options.out : options.out.parent_path();
  request.pick = options.pick == "all" ? pipeline::ImportPick::All : pipeline::ImportPick::Compass;
  request.distance_mm = options.distance_mm;
  if (!options.white.empty())
    request.white_dir = options.white;
  request.mm_per_px = options.mm_per_px;
  if (!options.checkerboard.empty()) {
    const auto corners = parse_corners(options.inner_corners);
    if (!corners)
      throw CLI::ValidationError(
          "--inner-corners",
          "expected CxR, e.g. 9x6 (each 2 to 10000), got \"" + options.inner_corners + "\"");
    request.checkerboard = pipeline::ImportCheckerboard{options.checkerboard, corners->first,
                                                        corners->second, *options.square_mm};
  }
  if (!options.response.empty()) {
    request.response = parse_response(options.response);
    if (!request.response)
      throw CLI::ValidationError(
          "--response",
          "expected srgb, linear or gamma:G with G > 0, got \"" + options.response + "\"");
  }
  return request;
}

// The pipeline's own detector, so an import fails now rather than at
// `horizon process` when the board cannot be found.
void check_board(const cv::Mat& image, const pipeline::ImportCheckerboard& board) {
  try {
    pipeline::fit_checkerboard(image, {board.inner_cols, board.inner_rows, board.square_mm});
  } catch (const pipeline::GeometryError& error) {
    throw pipeline::ImportError(board.image.string() + ": " + error.what());
  }
}

void print_report(const pipeline::ImportReport& report, const pipeline::ImportRequest& request) {
  std::cout << std::fixed << std::setprecision(1);
  std::cout << "images matched to lights by " << report.matched_by << "\n";
  std::cout << "lamp  image                          azimuth  elevation\n";
  for (const auto& lamp : report.lamps) {
    std::cout << std::left << std::setw(6) << lamp.name << std::setw(30) << lamp.source_file
              << std::right << std::setw(8) << lamp.angles.azimuth_deg << std::setw(11)
              << lamp.angles.elevation_deg;
    if (lamp.pick)
      std::cout << "  (" << lamp.pick->off_deg << " deg from " << lamp.name << ")";
    std::cout << "\n";
  }
  for (const auto& warning : report.warnings)
    std::cerr << "horizon import: warning: " << warning << "\n";
  std::cout << "session written to " << request.out.string() << " (" << report.lamps.size()
            << " lamps, white reference: "
            << (report.manifest.white_reference == pipeline::WhiteReference::Images ? "images"
                                                                                    : "none")
            << ")\n";
}

int run_import(const ImportOptions& options) {
  pipeline::ImportRequest request = to_request(options);
  if (!may_write_output("import", request.out, "--out", false))
    return kExitFailure;
  request.check_checkerboard = &check_board;
  try {
    print_report(pipeline::import_capture(request), request);
  } catch (const pipeline::ImportError& error) {
    std::cerr << "horizon import: " << error.what() << "\n";
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

void add_import_command(CLI::App& app, Action& run) {
  auto options = std::make_shared<ImportOptions>();
  CLI::App* command = app.add_subcommand(
      "import",
      "Make a session folder (horizon-session/2) of an existing dome capture: a folder of "
      "JPEG, PNG or TIFF images and a relight .lp or .dome light file");
  command->add_option("IMAGES_DIR", options->images, "folder of the capture's images")
      ->required()
      ->check(CLI::ExistingDirectory);
  command->add_option("--lights", options->lights, "light file: relight .lp, or .dome JSON")
      ->required()
      ->check(CLI::ExistingFile);
  command->add_option("--out,-o", options->out, "session folder to write (must not exist)")
      ->required();
  command
      ->add_option("--pick", options->pick,
                   "compass (default): the 8 lights nearest N NE E SE S SW W NW; all: every light")
      ->check(CLI::IsMember({"compass", "all"}));
  command
      ->add_option("--distance-mm", options->distance_mm,
                   "distance at which lights given as directions are placed (default 1e6 mm: "
                   "effectively directional)")
      ->check(CLI::PositiveNumber);
  command
      ->add_option("--white", options->white,
                   "folder of white reference images, named (or ordered) like IMAGES_DIR's")
      ->check(CLI::ExistingDirectory);
  CLI::Option* scale =
      command->add_option("--mm-per-px", options->mm_per_px, "image scale on the target plane")
          ->check(CLI::PositiveNumber);
  CLI::Option* board = command
                           ->add_option("--checkerboard", options->checkerboard,
                                        "image of a checkerboard on the target plane")
                           ->check(CLI::ExistingFile);
  CLI::Option* corners = command->add_option("--inner-corners", options->inner_corners,
                                             "the checkerboard's inner corners, CxR (e.g. 9x6)");
  CLI::Option* square =
      command->add_option("--square-mm", options->square_mm, "the checkerboard's square side, mm")
          ->check(CLI::PositiveNumber);
  scale->excludes(board);
  board->needs(corners)->needs(square);
  corners->needs(board);
  square->needs(board);
  command->add_option("--response", options->response,
                      "camera response: srgb, linear or gamma:G (default: srgb for 8-bit images, "
                      "linear for 16-bit)");
  command->callback([&run, command, options] {
    if (command->count("--mm-per-px") + command->count("--checkerboard") == 0)
      throw CLI::RequiredError("--mm-per-px or --checkerboard (the geometry)");
    to_request(*options);  // usage errors now, with exit status 2
    run = [options] { return run_import(*options); };
  });
}

}  // namespace horizon::cli

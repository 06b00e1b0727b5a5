// A session's maps folder, its relit preview and relighting at any light.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "horizon/pipeline/io/maps.hpp"
#include "horizon/pipeline/relight.hpp"
#include "routes_internal.hpp"

namespace horizon::daemon::api::detail {

namespace fs = std::filesystem;

namespace {

std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw ApiError(404, "not_found", file.filename().string() + " cannot be read");
  }
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string content_type_of(const fs::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".json") {
    return "application/json";
  }
  if (ext == ".png") {
    return "image/png";
  }
  if (ext == ".tif" || ext == ".tiff") {
    return "image/tiff";
  }
  return "application/octet-stream";
}

// Every regular file of the folder, relative ("maps.json", "horizon/N.png").
// A request is served only when it names one of these exactly, so no
// spelling of a path can reach outside the folder.
std::set<std::string> files_in(const fs::path& folder) {
  std::set<std::string> files;
  std::error_code error;
  for (fs::recursive_directory_iterator it(folder, error), end; !error && it != end;
       it.increment(error)) {
    if (it->is_regular_file(error) && !it->is_symlink(error)) {
      files.insert(fs::relative(it->path(), folder, error).generic_string());
    }
  }
  return files;
}

fs::path maps_folder_of(const RouteContext& context, const std::string& id) {
  require_id(id, "session");
  context.store.session(id);  // 404 for an unknown session
  const fs::path folder = context.store.maps_folder(id);
  if (!fs::exists(folder / "maps.json")) {
    throw ApiError(404, "not_found", "session " + id + " has no maps yet");
  }
  return folder;
}

ApiReply maps_file(const RouteContext& context, const ApiRequest& request) {
  const fs::path folder = maps_folder_of(context, request.captures.at(0));
  const std::string& file = request.captures.at(1);
  if (file.find("..") != std::string::npos || file.front() == '/') {
    throw ApiError(400, "invalid_argument", "\"" + file + "\" is not a file of the maps folder");
  }
  if (files_in(folder).count(file) == 0) {
    throw ApiError(404, "not_found", "the maps folder has no file \"" + file + "\"");
  }
  return ApiReply::bytes(read_bytes(folder / file), content_type_of(file));
}

ApiReply preview(const RouteContext& context, const ApiRequest& request) {
  const std::string& id = request.captures.at(0);
  require_id(id, "session");
  const SessionInfo info = context.store.session(id);
  for (const fs::path& file :
       {context.store.maps_folder(id) / "preview.png", info.folder / "preview.png"}) {
    if (fs::exists(file)) {
      return ApiReply::bytes(read_bytes(file), "image/png");
    }
  }
  throw ApiError(404, "not_found", "session " + id + " has no relit preview yet");
}

double angle_of(const ApiRequest& request, const char* key, double low, double high,
                bool low_included) {
  const std::optional<std::string> text = request.query_value(key);
  const std::string range = std::string(low_included ? "[" : "(") + std::to_string(int(low)) +
                            ", " + std::to_string(int(high)) + (low_included ? ")" : "]");
  const std::string problem = std::string(key) + " must be degrees in " + range;
  if (!text || text->empty()) {
    throw ApiError(400, "invalid_argument", "missing " + std::string(key) + ": " + problem);
  }
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(*text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  const bool in_range =
      low_included ? (value >= low && value < high) : (value > low && value <= high);
  if (used != text->size() || !std::isfinite(value) || !in_range) {
    throw ApiError(400, "invalid_argument", problem + ", not \"" + *text + "\"");
  }
  return value;
}

// The last maps read, so a kiosk's slider does not decode every map per frame.
class MapsCache {
 public:
  std::shared_ptr<const pipeline::Maps> get(const fs::path& folder) {
    const auto written = fs::last_write_time(folder / "maps.json");
    const std::lock_guard lock(mutex_);
    if (!maps_ || folder_ != folder || written_ != written) {
      maps_ = std::make_shared<const pipeline::Maps>(pipeline::read_maps(folder));
      folder_ = folder;
      written_ = written;
    }
    return maps_;
  }

 private:
  std::mutex mutex_;
  fs::path folder_;
  fs::file_time_type written_;
  std::shared_ptr<const pipeline::Maps> maps_;
};

ApiReply relight(const RouteContext& context, MapsCache& cache, const ApiRequest& request) {
  pipeline::RelightLight light;
  light.azimuth_deg = angle_of(request, "azimuth", 0.0, 360.0, true);
  light.elevation_deg = angle_of(request, "elevation", 0.0, 90.0, false);
  const std::shared_ptr<const pipeline::Maps> maps =
      cache.get(maps_folder_of(context, request.captures.at(0)));
  const pipeline::RelitImage image = pipeline::relight(*maps, light);
  std::vector<unsigned char> png;
  // The scale of `horizon relight` and of the preview, so all three compare.
  if (!cv::imencode(".png", pipeline::relit_to_16bit(image.radiance), png)) {
    throw std::runtime_error("the relit image could not be encoded as PNG");
  }
  return ApiReply::bytes(std::string(png.begin(), png.end()), "image/png");
}

}  // namespace

void add_maps_routes(HttpServer& server, const Context& context) {
  server.get("/sessions/([^/]+)/maps/(.+)", guarded([context](const ApiRequest& request) {
               return maps_file(*context, request);
             }));
  server.get("/sessions/([^/]+)/preview\\.png",
             guarded([context](const ApiRequest& request) { return preview(*context, request); }));
  auto cache = std::make_shared<MapsCache>();
  server.get("/sessions/([^/]+)/relight", guarded([context, cache](const ApiRequest& request) {
               return relight(*context, *cache, request);
             }));
}

}  // namespace horizon::daemon::api::detail

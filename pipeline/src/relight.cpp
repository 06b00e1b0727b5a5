#include "horizon/pipeline/relight.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "azimuth_bracket.hpp"
#include "horizon/pipeline/geometry.hpp"
#include "horizon/pipeline/io/directions.hpp"

namespace horizon::pipeline {
namespace {

using detail::kStandardStepDeg;
using detail::wrap_azimuth;
constexpr double kDegPerRad = 180.0 / CV_PI;

// Every horizon map of the maps folder and their ring of azimuths: the eight
// standard directions at least, and any between them (16 or 32 directions),
// whatever the order of maps.directions.
struct Horizons {
  std::vector<const cv::Mat*> maps;
  detail::DirectionRing ring;
};

// Index into kStandardDirections of a standard azimuth, or -1.
int standard_index(double azimuth_deg) {
  const double a = wrap_azimuth(azimuth_deg);
  const double k = std::round(a / kStandardStepDeg);
  if (std::abs(a - k * kStandardStepDeg) > 1e-6) {
    return -1;
  }
  return static_cast<int>(k) % static_cast<int>(kStandardDirections.size());
}

void check_map(const Maps& maps, const HorizonMap& direction) {
  const cv::Mat& m = direction.elevation_deg;
  if (m.type() != CV_32FC1 || m.cols != maps.width || m.rows != maps.height) {
    throw std::invalid_argument("relight: the horizon map of " + direction.name + " is not a " +
                                std::to_string(maps.width) + "x" + std::to_string(maps.height) +
                                " CV_32FC1 map");
  }
}

Horizons horizons_of(const Maps& maps) {
  std::array<bool, kStandardDirections.size()> standard{};
  std::vector<const cv::Mat*> found;
  std::vector<double> azimuths;
  for (const HorizonMap& direction : maps.directions) {
    const double a = wrap_azimuth(direction.azimuth_deg);
    const bool repeated = std::any_of(azimuths.begin(), azimuths.end(),
                                      [&](double b) { return std::abs(a - b) < 1e-6; });
    if (repeated) {
      continue;
    }
    check_map(maps, direction);
    if (const int k = standard_index(a); k >= 0) {
      standard[static_cast<std::size_t>(k)] = true;
    }
    found.push_back(&direction.elevation_deg);
    azimuths.push_back(a);
  }
  std::string missing;
  for (std::size_t k = 0; k < standard.size(); ++k) {
    if (!standard[k]) {
      missing += (missing.empty() ? "" : " ") + std::string(kStandardDirections[k].name);
    }
  }
  if (!missing.empty()) {
    throw std::invalid_argument("relight: the maps lack the horizon map(s) of " + missing +
                                "; all eight standard directions (" + standard_direction_names() +
                                ") are needed");
  }
  return {std::move(found), detail::DirectionRing(azimuths)};
}

// The two directions around an azimuth and the weight of the second.
struct Bracket {
  int lower;
  int upper;
  float t;  // 0 at `lower`, 1 at `upper`
};

Bracket bracket(const Horizons& horizons, double azimuth_deg) {
  const detail::AzimuthBracket b = horizons.ring.bracket(azimuth_deg);
  return {b.lower, b.upper, static_cast<float>(b.weight)};
}

// One row of each map, so a pixel's interpolation is two loads.
struct HorizonRows {
  std::vector<const float*> rows;

  HorizonRows(const Horizons& horizons, int row) {
    rows.reserve(horizons.maps.size());
    for (const cv::Mat* map : horizons.maps) {
      rows.push_back(map->ptr<float>(row));
    }
  }
  float at(int col, const Bracket& b) const {
    return rows[static_cast<std::size_t>(b.lower)][col] * (1.0f - b.t) +
           rows[static_cast<std::size_t>(b.upper)][col] * b.t;
  }
};

// The light as one pixel sees it, in single precision: enough for horizon maps
// stored in 90/65535 degree steps, and float trigonometry is cheaper per pixel.
struct PixelLight {
  cv::Vec3f direction;  // unit, toward the light
  float elevation_deg;
  Bracket bracket;
};

PixelLight directional_light(const RelightLight& light, const Horizons& horizons) {
  const double az = light.azimuth_deg / kDegPerRad;
  const double el = light.elevation_deg / kDegPerRad;
  const cv::Vec3d l(std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), std::sin(el));
  // Keep the caller's angles rather than re-deriving them from l: at 90 degrees
  // the azimuth is lost, and a standard azimuth must hit its map exactly.
  return {cv::Vec3f(l), static_cast<float>(light.elevation_deg),
          bracket(horizons, light.azimuth_deg)};
}

PixelLight positional_light(const cv::Vec3d& lamp, const cv::Matx33d& h, const Horizons& horizons,
                            int col, int row) {
  const cv::Point2d p = pixel_to_world(h, col, row);
  const LampRay ray = lamp_ray(lamp, static_cast<float>(p.x), static_cast<float>(p.y));
  const cv::Vec3f& l = ray.direction;
  const float azimuth = std::atan2(l[0], l[1]) * static_cast<float>(kDegPerRad);
  const float elevation = std::asin(std::min(l[2], 1.0f)) * static_cast<float>(kDegPerRad);
  return {l, elevation, bracket(horizons, azimuth)};
}

void check_light(const RelightLight& light) {
  if (light.kind == RelightLight::Kind::directional) {
    if (!std::isfinite(light.azimuth_deg)) {
      throw std::invalid_argument("relight: the light's azimuth is not a finite number");
    }
    if (!(light.elevation_deg > 0.0 && light.elevation_deg <= 90.0)) {
      throw std::invalid_argument("relight: the light's elevation must be above 0 and at most " +
                                  std::string("90 degrees (at or below the plane it lights ") +
                                  "nothing), got " + std::to_string(light.elevation_deg));
    }
    return;
  }
  const cv::Vec3d& p = light.position_mm;
  if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
    throw std::invalid_argument("relight: the light's position is not finite");
  }
  if (!(p[2] > 0.0)) {
    throw std::invalid_argument(
        "relight: the light must be above the target plane (z > 0 mm), got z = " +
        std::to_string(p[2]) + " mm");
  }
}

void check_inputs(const Maps& maps, const RelightParams& params) {
  const cv::Size size(maps.width, maps.height);
  if (maps.normals.type() != CV_32FC3 || maps.normals.size() != size) {
    throw std::invalid_argument("relight: the normals must be a CV_32FC3 map of the maps' size");
  }
  if (maps.albedo.type() != CV_32FC1 || maps.albedo.size() != size) {
    throw std::invalid_argument("relight: the albedo must be a CV_32FC1 map of the maps' size");
  }
  if (!(params.soft_edge_deg >= 0.0) || !std::isfinite(params.soft_edge_deg)) {
    throw std::invalid_argument("relight: soft_edge_deg must be 0 or more");
  }
  if (!(params.ambient >= 0.0) || !std::isfinite(params.ambient)) {
    throw std::invalid_argument("relight: ambient must be 0 or more");
  }
}

// The visibility ramp, set up once per image.
struct Edge {
  bool soft;
  float inverse_width;

  explicit Edge(double soft_edge_deg)
      : soft(soft_edge_deg > 0.0),
        inverse_width(soft ? static_cast<float>(1.0 / soft_edge_deg) : 0.0f) {}

  float visibility(float elevation_deg, float horizon_deg) const {
    if (!soft) {
      return elevation_deg >= horizon_deg ? 1.0f : 0.0f;
    }
    return std::clamp((elevation_deg - horizon_deg) * inverse_width + 0.5f, 0.0f, 1.0f);
  }
};

struct RowOut {
  float* radiance;
  float* visibility;
  uchar* cast_shadow;
  uchar* attached;
};

void shade(const cv::Vec3f& n, float albedo, const PixelLight& light, float horizon,
           const Edge& edge, float ambient, RowOut& out, int col) {
  // The pipeline stores a zero normal where it has none, and normals.png turns
  // that into components of 1.5e-5, so anything far shorter than unit (or NaN) counts.
  const bool has_normal = n.dot(n) > 0.25f;
  const float cosine = has_normal ? n.dot(light.direction) : 0.0f;
  const float v = edge.visibility(light.elevation_deg, horizon);
  const bool faces_light = cosine > 0.0f;
  out.visibility[col] = v;
  out.attached[col] = faces_light ? 0 : 255;
  // The mask is the hard test whatever the soft edge, so it keeps the horizon maps' meaning.
  out.cast_shadow[col] = faces_light && light.elevation_deg < horizon ? 255 : 0;
  const float lit = faces_light ? cosine * v : 0.0f;
  out.radiance[col] = albedo * (lit + ambient);
}

RelitImage allocate(cv::Size size) {
  return {cv::Mat(size, CV_32FC1), cv::Mat(size, CV_32FC1), cv::Mat(size, CV_8UC1),
          cv::Mat(size, CV_8UC1)};
}

// Runs `light_at(col, row)` -> PixelLight for every pixel, rows in parallel.
template <typename LightAt>
void shade_all(const Maps& maps, const Horizons& horizons, const RelightParams& params,
               LightAt light_at, RelitImage& out) {
  const Edge edge(params.soft_edge_deg);
  const auto ambient = static_cast<float>(params.ambient);
  cv::parallel_for_(cv::Range(0, maps.height), [&](const cv::Range& rows) {
    for (int row = rows.start; row < rows.end; ++row) {
      const HorizonRows horizon(horizons, row);
      const auto* normal = maps.normals.ptr<cv::Vec3f>(row);
      const float* albedo = maps.albedo.ptr<float>(row);
      RowOut dst{out.radiance.ptr<float>(row), out.visibility.ptr<float>(row),
                 out.cast_shadow.ptr<uchar>(row), out.attached.ptr<uchar>(row)};
      for (int col = 0; col < maps.width; ++col) {
        const PixelLight light = light_at(col, row);
        shade(normal[col], albedo[col], light, horizon.at(col, light.bracket), edge, ambient, dst,
              col);
      }
    }
  });
}

}  // namespace

cv::Mat horizon_toward(const Maps& maps, double azimuth_deg) {
  if (!std::isfinite(azimuth_deg)) {
    throw std::invalid_argument("horizon_toward: the azimuth is not a finite number");
  }
  const Horizons horizons = horizons_of(maps);
  const Bracket b = bracket(horizons, azimuth_deg);
  cv::Mat out(maps.height, maps.width, CV_32FC1);
  cv::parallel_for_(cv::Range(0, maps.height), [&](const cv::Range& rows) {
    for (int row = rows.start; row < rows.end; ++row) {
      const HorizonRows horizon(horizons, row);
      auto* dst = out.ptr<float>(row);
      for (int col = 0; col < maps.width; ++col) {
        dst[col] = horizon.at(col, b);
      }
    }
  });
  return out;
}

RelitImage relight(const Maps& maps, const RelightLight& light, const RelightParams& params) {
  check_light(light);
  check_inputs(maps, params);
  const Horizons horizons = horizons_of(maps);
  RelitImage out = allocate({maps.width, maps.height});
  if (light.kind == RelightLight::Kind::directional) {
    const PixelLight fixed = directional_light(light, horizons);
    shade_all(
        maps, horizons, params, [&](int, int) { return fixed; }, out);
  } else {
    const cv::Vec3d lamp = light.position_mm;
    const cv::Matx33d h = maps.homography_px_to_mm;
    shade_all(
        maps, horizons, params,
        [&](int col, int row) { return positional_light(lamp, h, horizons, col, row); }, out);
  }
  return out;
}

cv::Mat relit_to_16bit(const cv::Mat& radiance) {
  cv::Mat stored;
  // convertTo rounds to nearest and saturates to [0, 65535].
  radiance.convertTo(stored, CV_16U, kRelitWhiteLevel * 65535.0);
  return stored;
}

}  // namespace horizon::pipeline

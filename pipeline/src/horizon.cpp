#include "horizon/pipeline/horizon.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <unordered_map>

#include "azimuth_bracket.hpp"
#include "horizon/pipeline/geometry.hpp"
#include "horizon/pipeline/io/directions.hpp"
#include "horizon_sweep.hpp"
#include "zeroed_mat.hpp"

namespace horizon::pipeline {
namespace {

constexpr int kDirections = 8;
constexpr double kDegrees = 180.0 / CV_PI;

int wrap(int k) {
  return ((k % kDirections) + kDirections) % kDirections;
}

using detail::DirectionEvents;
using detail::RidgeAt;
using Ridge = detail::SweepRidge;

std::vector<cv::Point> ridge_pixels(const cv::Mat& ridge) {
  std::vector<cv::Point> pixels;
  cv::findNonZero(ridge, pixels);
  return pixels;
}

// The height of each of the own lamp's ridge pixels averaged with the ridge
// pixels of its two neighbours within the radius, with its occluding point
// (ridges are sparse: a loop over them costs far less than filtering whole
// images).
RidgeAt combined_ridges(int k, const std::vector<LampRidges>& ridges,
                        const std::vector<cv::Point>& own_pixels, double radius) {
  const LampRidges& own = ridges[static_cast<size_t>(k)];
  RidgeAt out;
  out.reserve(own_pixels.size() * 3);
  const int reach = static_cast<int>(std::floor(radius));
  const cv::Rect image({0, 0}, own.ridge.size());
  for (const cv::Point& p : own_pixels) {
    double sum = 0.0;
    int count = 0;
    for (const int n : {k - 1, k, k + 1}) {
      const LampRidges& r = ridges[static_cast<size_t>(wrap(n))];
      for (int dr = -reach; dr <= reach; ++dr) {
        for (int dc = -reach; dc <= reach; ++dc) {
          const cv::Point q = p + cv::Point(dc, dr);
          if (dr * dr + dc * dc > radius * radius || !image.contains(q) ||
              !r.ridge.at<std::uint8_t>(q))
            continue;
          sum += r.height_mm.at<float>(q);
          ++count;
        }
      }
    }
    out[p.y * own.ridge.cols + p.x] = {own.point_mm.at<cv::Vec2f>(p),
                                       static_cast<float>(sum / std::max(count, 1))};
  }
  return out;
}

// A ridge one pixel wide and 8-connected can be crossed diagonally by a line
// without a common pixel; grown by a 4-neighbour cross it cannot. The grown
// pixels take the ridge's height and occluding point (the highest source's,
// the first in row-major order among equals).
void thicken(cv::Mat& mask, RidgeAt& at, const std::vector<cv::Point>& source) {
  const cv::Rect image({0, 0}, mask.size());
  RidgeAt grown;
  grown.reserve(source.size() * 2);
  for (const cv::Point& p : source) {
    const Ridge ridge = at.at(p.y * mask.cols + p.x);
    for (const cv::Point d :
         {cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1), cv::Point(0, -1)}) {
      const cv::Point q = p + d;
      const int key = q.y * mask.cols + q.x;
      if (!image.contains(q) || at.count(key))
        continue;
      const auto [it, added] = grown.try_emplace(key, ridge);
      if (!added && it->second.height >= ridge.height)
        continue;  // a higher neighbour grew here already
      it->second = ridge;
    }
  }
  for (const auto& [key, ridge] : grown) {
    mask.at<std::uint8_t>(key / mask.cols, key % mask.cols) = 255;
    at.emplace(key, ridge);
  }
}

// Opposing ridges (lamps on the far side) stop the walk, except inside the
// region all three valid lamps left in shadow (there the surface is lower
// than the ridges around it); grown by a 4-neighbour cross, never on a valid
// ridge. Painted at the opposing lamps' ridge pixels only (ridges are
// sparse): the same pixels as the OR of their masks, cleared where the three
// shadows meet, dilated by the cross and cleared on the valid ridges.
cv::Mat opposing_ridges(int k, const std::vector<LampShadows>& shadows,
                        const std::vector<std::vector<cv::Point>>& ridge_pixels,
                        const cv::Mat& valid, int opposing_span) {
  const cv::Size size = valid.size();
  cv::Mat grown = detail::zeroed_mat(size, CV_8UC1);
  const cv::Mat& own = shadows[static_cast<size_t>(k)].shadow;
  const cv::Mat& before = shadows[static_cast<size_t>(wrap(k - 1))].shadow;
  const cv::Mat& after = shadows[static_cast<size_t>(wrap(k + 1))].shadow;
  const cv::Rect image({0, 0}, size);
  for (int n = k + 4 - opposing_span; n <= k + 4 + opposing_span; ++n) {
    for (const cv::Point& p : ridge_pixels[static_cast<size_t>(wrap(n))]) {
      if ((own.at<std::uint8_t>(p) & before.at<std::uint8_t>(p) & after.at<std::uint8_t>(p)) != 0)
        continue;
      for (const cv::Point d : {cv::Point(0, 0), cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1),
                                cv::Point(0, -1)}) {
        const cv::Point q = p + d;
        if (image.contains(q) && !valid.at<std::uint8_t>(q))
          grown.at<std::uint8_t>(q) = 255;
      }
    }
  }
  return grown;
}

// `ridge_pixels[n]`: the ridge pixels of lamp n.
DirectionEvents direction_events(int k, const std::vector<LampShadows>& shadows,
                                 const std::vector<LampRidges>& ridges,
                                 const std::vector<std::vector<cv::Point>>& ridge_pixels,
                                 const HorizonParams& params) {
  const LampRidges& own = ridges[static_cast<size_t>(k)];
  const std::vector<cv::Point>& own_pixels = ridge_pixels[static_cast<size_t>(k)];
  DirectionEvents e;
  // The own lamp's ridge, copied at its pixels only.
  e.valid = detail::zeroed_mat(own.ridge.size(), CV_8UC1);
  for (const cv::Point& p : own_pixels)
    e.valid.at<std::uint8_t>(p) = own.ridge.at<std::uint8_t>(p);
  e.ridges = combined_ridges(k, ridges, own_pixels, params.combine_radius_px);
  thicken(e.valid, e.ridges, own_pixels);
  e.opposing = opposing_ridges(k, shadows, ridge_pixels, e.valid, params.opposing_span);
  return e;
}

// A lower bound of the sine of every lamp's elevation (lamp_ray's
// direction[2]) at every pixel, or -1. The pixel farthest from a lamp's foot
// point is a corner of the image: the homography maps the image to a convex
// quadrilateral when w has one sign at its four corners (w is affine in the
// pixel, so the line at infinity does not cross the image),
// and the distance to a point is convex. The margin covers lamp_ray's float
// arithmetic and world_positions' float positions many times over.
double lowest_lamp_sine(const std::vector<cv::Vec3d>& lamps_mm, const cv::Matx33d& px_to_mm,
                        cv::Size size) {
  constexpr double kFloatMargin = 1e-4;
  double lowest = 1.0;
  const double sign = (px_to_mm * cv::Vec3d(0.0, 0.0, 1.0))[2] > 0.0 ? 1.0 : -1.0;
  for (const double col : {0.0, size.width - 1.0}) {
    for (const double row : {0.0, size.height - 1.0}) {
      const cv::Vec3d p = px_to_mm * cv::Vec3d(col, row, 1.0);
      if (!(sign * p[2] > 0.0))
        return -1.0;
      for (const cv::Vec3d& lamp : lamps_mm) {
        const double dx = lamp[0] - p[0] / p[2];
        const double dy = lamp[1] - p[1] / p[2];
        const double sine = lamp[2] / std::sqrt(dx * dx + dy * dy + lamp[2] * lamp[2]);
        if (!std::isfinite(sine))
          return -1.0;
        lowest = std::min(lowest, sine);
      }
    }
  }
  return lowest - kFloatMargin;
}

constexpr int kAgreementPasses = 8;

using DirectionRows = std::vector<float*>;          // one row per map
using MaskRows = std::vector<const std::uint8_t*>;  // one row per lamp

// One pass of the agreement at one pixel (docs/pipeline.md): each lamp's
// observation, in lamp order, with the smallest change of the two maps
// around its azimuth. Returns whether anything changed.
bool agree_at_pixel(const DirectionRows& h, const detail::DirectionRing& ring,
                    const MaskRows& cast_row, const MaskRows& valid_row, const MaskRows& shadow_row,
                    int col, float highest, const std::vector<cv::Vec3d>& lamps_mm, cv::Vec2f p,
                    double margin_deg, double every_lamp_above_deg) {
  const bool lit_agrees = highest == 0.0F || highest + margin_deg < every_lamp_above_deg;
  // A lit pixel whose every horizon is below its lamp needs nothing.
  const double highest_sine = std::sin((highest + margin_deg) / kDegrees);
  bool changed = false;
  for (size_t lamp = 0; lamp < lamps_mm.size(); ++lamp) {
    const bool cast = cast_row[lamp][col] != 0;
    if (!cast && lit_agrees)
      continue;
    const bool lit = !cast && valid_row[lamp][col] && !shadow_row[lamp][col];
    if (!cast && !lit)
      continue;
    const LampRay ray = lamp_ray(lamps_mm[lamp], p[0], p[1]);
    if (lit && highest_sine < ray.direction[2])
      continue;
    const double elevation = std::asin(ray.direction[2]) * kDegrees;
    const detail::AzimuthBracket bracket =
        ring.bracket(std::atan2(ray.direction[0], ray.direction[1]) * kDegrees);
    const double wb = bracket.weight;
    const double wa = 1.0 - wb;
    float& ha = h[static_cast<size_t>(bracket.lower)][col];
    float& hb = h[static_cast<size_t>(bracket.upper)][col];
    const double seen = wa * ha + wb * hb;
    // The smallest change of the two maps (least squares) that makes
    // their interpolation agree with the lamp's observation.
    double change = 0.0;
    if (cast && seen < elevation + margin_deg)
      change = elevation + margin_deg - seen;
    else if (lit && seen > elevation - margin_deg)
      change = std::max(0.0, elevation - margin_deg) - seen;
    if (change != 0.0) {
      const double norm = wa * wa + wb * wb;
      const float a = static_cast<float>(std::clamp(ha + change * wa / norm, 0.0, 90.0));
      const float b = static_cast<float>(std::clamp(hb + change * wb / norm, 0.0, 90.0));
      changed = changed || a != ha || b != hb;
      ha = a;
      hb = b;
    }
  }
  return changed;
}

}  // namespace

std::vector<HorizonMap> horizon_maps(const std::vector<LampShadows>& shadows,
                                     const std::vector<LampRidges>& ridges,
                                     const std::vector<cv::Vec3d>& lamps_mm,
                                     const cv::Matx33d& px_to_mm, const HorizonParams& params) {
  if (shadows.size() != kDirections)
    throw std::invalid_argument("horizon maps need the shadows and ridges of all eight lamps");
  // Every direction's sweep needs the world position of most pixels: once.
  return horizon_maps(shadows, ridges, lamps_mm, px_to_mm,
                      world_positions(px_to_mm, shadows[0].shadow.size()), params);
}

std::vector<HorizonMap> horizon_maps(const std::vector<LampShadows>& shadows,
                                     const std::vector<LampRidges>& ridges,
                                     const std::vector<cv::Vec3d>& lamps_mm,
                                     const cv::Matx33d& px_to_mm, const cv::Mat& world_mm,
                                     const HorizonParams& params) {
  if (shadows.size() != kDirections || ridges.size() != kDirections ||
      lamps_mm.size() != kDirections)
    throw std::invalid_argument("horizon maps need the shadows and ridges of all eight lamps");
  if (world_mm.size() != shadows[0].shadow.size() || world_mm.type() != CV_32FC2)
    throw std::invalid_argument("horizon maps need a CV_32FC2 world position per pixel");
  std::vector<HorizonMap> maps(kDirections);
  // Each lamp's ridge pixels serve its own direction and the opposing ones.
  std::vector<std::vector<cv::Point>> pixels(kDirections);
  cv::parallel_for_(cv::Range(0, kDirections), [&](const cv::Range& range) {
    for (int k = range.start; k < range.end; ++k)
      pixels[static_cast<size_t>(k)] = ridge_pixels(ridges[static_cast<size_t>(k)].ridge);
  });
  // One direction per worker: each direction's events are built serially.
  cv::parallel_for_(cv::Range(0, kDirections), [&](const cv::Range& range) {
    for (int k = range.start; k < range.end; ++k) {
      const StandardDirection& direction = kStandardDirections[static_cast<size_t>(k)];
      const DirectionEvents events = direction_events(k, shadows, ridges, pixels, params);
      maps[static_cast<size_t>(k)] = {
          direction.name, direction.azimuth_deg,
          detail::sweep_horizon(events, px_to_mm, world_mm, direction.azimuth_deg, params.rule), "",
          nlohmann::json::object()};
    }
  });
  if (params.agree_with_shadows)
    agree_with_shadows(maps, shadows, lamps_mm, px_to_mm, world_mm, params.agreement_margin_deg);
  return maps;
}

void agree_with_shadows(std::vector<HorizonMap>& maps, const std::vector<LampShadows>& shadows,
                        const std::vector<cv::Vec3d>& lamps_mm, const cv::Matx33d& px_to_mm,
                        const cv::Mat& world_mm, double margin_deg) {
  if (maps.size() < 2 || shadows.size() != lamps_mm.size() || shadows.empty())
    throw std::invalid_argument("the agreement needs the maps and one position per lamp");
  if (world_mm.size() != maps[0].elevation_deg.size() || world_mm.type() != CV_32FC2)
    throw std::invalid_argument("the agreement needs a CV_32FC2 world position per pixel");
  for (const LampShadows& lamp : shadows) {
    if (lamp.cast.size() != world_mm.size() || lamp.valid.size() != world_mm.size() ||
        lamp.shadow.size() != world_mm.size())
      throw std::invalid_argument("the agreement needs every lamp's shadows at the maps' size");
  }
  const cv::Size size = maps[0].elevation_deg.size();
  std::vector<double> azimuths;
  for (const HorizonMap& map : maps) {
    if (map.elevation_deg.size() != size || map.elevation_deg.type() != CV_32FC1)
      throw std::invalid_argument("the agreement needs every map CV_32FC1 at one size");
    azimuths.push_back(map.azimuth_deg);
  }
  const detail::DirectionRing ring(azimuths);
  // Below every lamp's elevation at every pixel: a lit pixel whose highest
  // horizon (with the margin) is lower needs no lamp's ray at all.
  const double lowest = lowest_lamp_sine(lamps_mm, px_to_mm, size);
  const double every_lamp_above_deg = lowest > 0.0 ? std::asin(lowest) * kDegrees : -1.0;
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    cv::Mat highest_row(1, size.width, CV_32FC1);
    cv::Mat any_cast_row(1, size.width, CV_8UC1);
    for (int row = rows.start; row < rows.end; ++row) {
      // Each pixel's highest horizon and whether any lamp saw cast shadow
      // there, for the whole row at once (OpenCV's vector code), before any
      // pixel is corrected (a correction changes its own pixel only): most
      // pixels need nothing more. The maps hold no NaN (atan2 of finite
      // values, clamps), so cv::max is std::max here.
      cv::max(maps[0].elevation_deg.row(row), 0.0, highest_row);
      shadows[0].cast.row(row).copyTo(any_cast_row);
      for (size_t k = 1; k < maps.size(); ++k)
        cv::max(highest_row, maps[k].elevation_deg.row(row), highest_row);
      for (size_t k = 1; k < shadows.size(); ++k)
        cv::bitwise_or(any_cast_row, shadows[k].cast.row(row), any_cast_row);
      const float* highest_at = highest_row.ptr<float>();
      const std::uint8_t* any_cast = any_cast_row.ptr<std::uint8_t>();
      DirectionRows h(maps.size());
      for (size_t k = 0; k < maps.size(); ++k)
        h[k] = maps[k].elevation_deg.ptr<float>(row);
      MaskRows cast_row(shadows.size()), valid_row(shadows.size()), shadow_row(shadows.size());
      for (size_t k = 0; k < shadows.size(); ++k) {
        cast_row[k] = shadows[k].cast.ptr<std::uint8_t>(row);
        valid_row[k] = shadows[k].valid.ptr<std::uint8_t>(row);
        shadow_row[k] = shadows[k].shadow.ptr<std::uint8_t>(row);
      }
      for (int col = 0; col < size.width; ++col) {
        // Then only cast shadow can disagree (as without any horizon).
        const bool lit_agrees =
            highest_at[col] == 0.0F || highest_at[col] + margin_deg < every_lamp_above_deg;
        if (lit_agrees && !any_cast[col])
          continue;
        // One lamp's correction can undo another's where their azimuths
        // share a pair of maps (a dome's lamps stand off the standard
        // azimuths): the corrections are repeated, each a projection onto
        // one lamp's constraint, until none changes anything.
        float highest = highest_at[col];
        for (int pass = 0; pass < kAgreementPasses; ++pass) {
          if (!agree_at_pixel(h, ring, cast_row, valid_row, shadow_row, col, highest, lamps_mm,
                              world_mm.ptr<cv::Vec2f>(row)[col], margin_deg, every_lamp_above_deg))
            break;
          highest = 0.0F;
          for (const float* map_row : h)
            highest = std::max(highest, map_row[col]);
        }
      }
    }
  });
}

}  // namespace horizon::pipeline

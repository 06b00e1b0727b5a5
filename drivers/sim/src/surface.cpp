#include "surface.hpp"

#include <cmath>
#include <numbers>

#include "horizon_sweep.hpp"
#include "marching.hpp"

namespace horizon::sim::detail {

namespace {

constexpr double kDegrees = 180.0 / std::numbers::pi;

cv::Vec2d compass(double azimuth_deg) {
  const double a = azimuth_deg / kDegrees;
  return {std::sin(a), std::cos(a)};
}

// The print seen by a pixel is averaged over its footprint, as a sensor integrates it.
float footprint_albedo(const HeightField& field, const cv::Point3d& p, double pixel_mm) {
  const double q = 0.25 * pixel_mm;
  return 0.25F * (field.albedo_at(p.x - q, p.y - q) + field.albedo_at(p.x + q, p.y - q) +
                  field.albedo_at(p.x - q, p.y + q) + field.albedo_at(p.x + q, p.y + q));
}

void view_pixel(const HeightField& field, const PinholeCamera& camera, int row, int col,
                SurfaceView& view) {
  const cv::Point3d p = first_hit(field, camera.center(), camera.ray(col, row));
  view.point_mm.at<cv::Vec3f>(row, col) = cv::Vec3f(cv::Vec3d(p.x, p.y, p.z));
  view.normal.at<cv::Vec3f>(row, col) = field.normal_at(p.x, p.y);
  view.albedo.at<float>(row, col) = footprint_albedo(field, p, camera.pixel_mm(p.z));
  if (!view.lobe.empty()) {
    const SpecularLobe lobe = field.lobe_at(p.x, p.y);
    view.lobe.at<cv::Vec2f>(row, col) = cv::Vec2f(lobe.alpha, lobe.f0);
  }
}

// How steeply the tangent plane rises toward a direction: the horizon's limit as
// t -> 0, which the sweep (starting one cell away) cannot see on its own. It
// keeps the horizon consistent with the attached shadows of the same normal.
double rise_toward(const cv::Vec3f& normal, const cv::Vec2d& dir) {
  const double along = normal[0] * dir[0] + normal[1] * dir[1];
  return -along / std::max(static_cast<double>(normal[2]), 1e-6);
}

// The exact horizon toward one compass direction, swept on the grid and
// sampled at each pixel's visible point.
void view_horizon(const HeightField& field, int k, SurfaceView& view) {
  cv::Mat& out = view.horizon_deg[static_cast<std::size_t>(k)];
  out.create(view.albedo.size(), CV_32FC1);
  const cv::Vec2d dir = compass(45.0 * k);
  const cv::Mat grid =
      horizon_tan_grid(field.height(), field.cell_mm(), static_cast<int>(std::lround(dir[0])),
                       -static_cast<int>(std::lround(dir[1])));
  cv::parallel_for_(cv::Range(0, out.rows), [&](const cv::Range& rows) {
    for (int row = rows.start; row < rows.end; ++row) {
      for (int col = 0; col < out.cols; ++col) {
        const cv::Vec3f& p = view.point_mm.at<cv::Vec3f>(row, col);
        const double swept = field.sample(grid, p[0], p[1], 0.0F);
        const double tan_h = std::max(swept, rise_toward(view.normal.at<cv::Vec3f>(row, col), dir));
        out.at<float>(row, col) = static_cast<float>(std::atan(tan_h) * kDegrees);
      }
    }
  });
}

// Cosine-weighted fraction of the sky above the horizon: cos^2 of the horizon
// elevation per direction, averaged over the eight directions.
cv::Mat sky_view_of(const SurfaceView& view) {
  cv::Mat sky = cv::Mat::zeros(view.albedo.size(), CV_32FC1);
  for (const cv::Mat& horizon : view.horizon_deg) {
    for (int row = 0; row < sky.rows; ++row) {
      const float* h = horizon.ptr<float>(row);
      float* out = sky.ptr<float>(row);
      for (int col = 0; col < sky.cols; ++col) {
        const double c = std::cos(h[col] / kDegrees);
        out[col] += static_cast<float>(c * c / 8.0);
      }
    }
  }
  return sky;
}

}  // namespace

SurfaceView view_surface(const HeightField& field, const PinholeCamera& camera) {
  const cv::Size size(camera.width, camera.height);
  SurfaceView view;
  view.point_mm.create(size, CV_32FC3);
  view.normal.create(size, CV_32FC3);
  view.albedo.create(size, CV_32FC1);
  if (field.has_specular()) {
    view.lobe.create(size, CV_32FC2);
  }
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int row = rows.start; row < rows.end; ++row) {
      for (int col = 0; col < size.width; ++col) {
        view_pixel(field, camera, row, col, view);
      }
    }
  });
  if (field.max_height() == field.min_height()) {
    // A flat target hides no sky: one shared map of zeros saves memory.
    view.horizon_deg.fill(cv::Mat::zeros(size, CV_32FC1));
    view.sky_view = cv::Mat::ones(size, CV_32FC1);
    return view;
  }
  for (int k = 0; k < 8; ++k) {
    view_horizon(field, k, view);
  }
  view.sky_view = sky_view_of(view);
  return view;
}

Direct direct_light(const HeightField& field, const cv::Vec3d& p, const cv::Vec3d& n,
                    const SimLamp& lamp, const SpecularLobe& lobe, const cv::Vec3d& eye) {
  const cv::Vec3d to_lamp = lamp.position_mm - p;
  const double distance2 = to_lamp.dot(to_lamp);
  const double cosine = n.dot(to_lamp) / std::sqrt(distance2);
  if (cosine <= 0.0) {
    return {Light::Attached, 0.0F, 0.0F};
  }
  if (blocked(field, {p[0], p[1], p[2]}, lamp.position_mm)) {
    return {Light::Cast, 0.0F, 0.0F};
  }
  const double scale = lamp.intensity * kReferenceDistanceMm * kReferenceDistanceMm;
  double irradiance = scale * cosine / distance2;
  if (lamp.beam) {
    irradiance *= beam_factor(*lamp.beam, lamp.position_mm, p);
  }
  if (lobe.f0 <= 0.0F) {
    return {Light::Lit, static_cast<float>(irradiance), 0.0F};
  }
  // Radiance in the sim's units (pi times the physical one, as a white
  // Lambertian surface's is the irradiance): pi f_s E.
  const double f = specular_brdf(lobe, n, cv::normalize(to_lamp), cv::normalize(eye - p));
  return {Light::Lit, static_cast<float>(irradiance),
          static_cast<float>(std::numbers::pi * f * irradiance)};
}

LampShading shade(const HeightField& field, const PinholeCamera& camera, const SurfaceView& surface,
                  const SimLamp& lamp) {
  const cv::Size size = surface.albedo.size();
  LampShading out{cv::Mat(size, CV_32FC1), cv::Mat::zeros(size, CV_8UC1),
                  cv::Mat::zeros(size, CV_8UC1), cv::Mat()};
  const bool specular = !surface.lobe.empty();
  if (specular) {
    out.specular.create(size, CV_32FC1);
  }
  const cv::Vec3d eye(camera.center().x, camera.center().y, camera.center().z);
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int row = rows.start; row < rows.end; ++row) {
      for (int col = 0; col < size.width; ++col) {
        SpecularLobe lobe;
        if (specular) {
          const cv::Vec2f& l = surface.lobe.at<cv::Vec2f>(row, col);
          lobe = {l[0], l[1]};
        }
        const Direct direct =
            direct_light(field, cv::Vec3d(surface.point_mm.at<cv::Vec3f>(row, col)),
                         cv::Vec3d(surface.normal.at<cv::Vec3f>(row, col)), lamp, lobe, eye);
        out.irradiance.at<float>(row, col) = direct.irradiance;
        if (specular) {
          out.specular.at<float>(row, col) = direct.specular;
        }
        out.cast.at<std::uint8_t>(row, col) = direct.state == Light::Cast ? 255 : 0;
        out.attached.at<std::uint8_t>(row, col) = direct.state == Light::Attached ? 255 : 0;
      }
    }
  });
  integrate_edges(field, camera, surface, lamp, out);
  return out;
}

}  // namespace horizon::sim::detail

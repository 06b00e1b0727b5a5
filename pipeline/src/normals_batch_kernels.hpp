// The batch kernels of normals_batch.hpp. Included inside a namespace of its
// own by each file that compiles them for one instruction set
// (normals_batch.cpp: the baseline; normals_batch_avx2.cpp: AVX2), after
// <cstdint> and normals_batch.hpp. No include guard, no includes and no
// standard-library calls here: an inline function instantiated with AVX2
// could be picked by the linker for the baseline code too (the builtins
// below are inlined instructions).
//
// Each function is one loop over the batch's pixels with the lamps unrolled
// inside; the pragma makes the unrolling happen before vectorisation. The
// expressions keep the order of the original per-pixel code (no reassociation
// without -ffast-math, no contraction into FMA with -ffp-contract=off), so
// vectorised and scalar results, and both instruction sets, give the same
// floats.

namespace {

// 1 when lamp k is in the mask, else 0. Conditions below combine with & and
// |, not && and ||: short-circuits are branches, which stop the vectoriser.
std::int32_t lamp_in(std::uint32_t mask, int k) {
  return static_cast<std::int32_t>((mask >> k) & 1u);
}

float norm_of(float x, float y, float z) {
  return __builtin_sqrtf(x * x + y * y + z * z);
}

}  // namespace

// The unit direction to lamp k of pixels at (x_mm, y_mm) on the target plane,
// as lamp_ray (geometry.hpp) computes it.
void lamp_directions(PixelBatch& b, int k, const LampPosition& lamp, const float* x_mm,
                     const float* y_mm) {
  const int n = b.size;
  const float dz = lamp.z;
  for (int i = 0; i < n; ++i) {
    const float dx = lamp.x - x_mm[i];
    const float dy = lamp.y - y_mm[i];
    const float d = __builtin_sqrtf(dx * dx + dy * dy + dz * dz);
    b.lx[k][i] = dx / d;
    b.ly[k][i] = dy / d;
    b.lz[k][i] = dz / d;
  }
}

void select_initial_lamps(PixelBatch& b, const FitLimits& limits) {
  const int n = b.size;
  for (int i = 0; i < n; ++i) {
    const std::uint32_t usable = b.usable[i];
    float brightest = 0.0f;
#pragma GCC unroll 8
    for (int k = 0; k < kMaxLamps; ++k) {
      const float v = b.value[k][i];
      brightest = (lamp_in(usable, k) & (brightest < v)) != 0 ? v : brightest;
    }
    const float floor = limits.shadow_fraction * brightest;
    std::uint32_t used = 0;
#pragma GCC unroll 8
    for (int k = 0; k < kMaxLamps; ++k) {
      used |= static_cast<std::uint32_t>(lamp_in(usable, k) & (b.value[k][i] > floor)) << k;
    }
    b.used[i] = used;
  }
}

// Unused lamps enter with weight 0, which keeps the loop branch-free.
void fit_used_lamps(PixelBatch& b) {
  const int n = b.size;
  for (int i = 0; i < n; ++i) {
    const std::uint32_t used = b.used[i];
    float xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
    float bx = 0, by = 0, bz = 0;
#pragma GCC unroll 8
    for (int k = 0; k < kMaxLamps; ++k) {
      const float w = static_cast<float>(lamp_in(used, k));
      const float lx = b.lx[k][i], ly = b.ly[k][i], lz = b.lz[k][i], v = b.value[k][i];
      const float x = w * lx, y = w * ly, z = w * lz;
      xx += x * lx;
      xy += x * ly;
      xz += x * lz;
      yy += y * ly;
      yz += y * lz;
      zz += z * lz;
      bx += x * v;
      by += y * v;
      bz += z * v;
    }
    // The inverse by cofactors; unusable when near singular (the used
    // lamps' directions nearly coplanar).
    const float c_xx = yy * zz - yz * yz;
    const float c_xy = xz * yz - xy * zz;
    const float c_xz = xy * yz - xz * yy;
    const float det = xx * c_xx + xy * c_xy + xz * c_xz;
    const float r = 1.0f / det;
    const float m_xx = c_xx * r, m_xy = c_xy * r, m_xz = c_xz * r;
    const float m_yy = (xx * zz - xz * xz) * r;
    const float m_yz = (xz * xy - xx * yz) * r;
    const float m_zz = (xx * yy - xy * xy) * r;
    b.inverse[0][i] = m_xx;
    b.inverse[1][i] = m_xy;
    b.inverse[2][i] = m_xz;
    b.inverse[3][i] = m_yy;
    b.inverse[4][i] = m_yz;
    b.inverse[5][i] = m_zz;
    b.gx[i] = m_xx * bx + m_xy * by + m_xz * bz;
    b.gy[i] = m_xy * bx + m_yy * by + m_yz * bz;
    const float gz = m_xz * bx + m_yz * by + m_zz * bz;
    b.gz[i] = gz;
    b.ok[i] = static_cast<std::int32_t>(!(__builtin_fabsf(det) < 1e-6f)) & (gz > 0.0f);
  }
}

// A lamp seen at a grazing angle wins (the first such). Otherwise, relative
// to each lamp's leave-one-out prediction (a shadowed lamp cannot hide by
// pulling the fit toward itself): the darkest below shadow_ratio (a shadow),
// unless a glint, above highlight_ratio and by more than min_glint_excess
// of the albedo, is farther off than it in units of light. A glint pulls the
// fit toward its lamp, so that a low lamp opposite (a small value, very
// sensitive to the normal) looks dark by a large factor but by little light:
// the glint goes first. A shadow, missing most of its lamp's light, stays
// ahead of the lit lamps it makes look a little bright. The excess keeps a
// lamp near grazing, whose small prediction makes noise into large ratios,
// from being taken for a glint. A lamp no other lamp constrains (leverage
// near 1) is never chosen.
void find_worst_lamps(PixelBatch& b, const FitLimits& limits) {
  const int n = b.size;
  for (int i = 0; i < n; ++i) {
    const std::uint32_t used = b.used[i];
    const float gx = b.gx[i], gy = b.gy[i], gz = b.gz[i];
    const float m_xx = b.inverse[0][i], m_xy = b.inverse[1][i], m_xz = b.inverse[2][i];
    const float m_yy = b.inverse[3][i], m_yz = b.inverse[4][i], m_zz = b.inverse[5][i];
    const float albedo = norm_of(gx, gy, gz);
    const float grazing = limits.min_cosine * albedo;
    const float min_excess = limits.min_glint_excess * albedo;
    std::int32_t first_grazing = -1;
    std::int32_t darkest = -1;
    float darkest_ratio = limits.shadow_ratio;
    float darkest_deficit = 0.0f;
    std::int32_t glint = -1;
    float glint_excess = 0.0f;
#pragma GCC unroll 8
    for (int k = 0; k < kMaxLamps; ++k) {
      const float x = b.lx[k][i], y = b.ly[k][i], z = b.lz[k][i], v = b.value[k][i];
      const std::int32_t in_fit = lamp_in(used, k);
      const float predicted = x * gx + y * gy + z * gz;
      first_grazing =
          (in_fit & (first_grazing < 0) & (predicted <= grazing)) != 0 ? k : first_grazing;
      // l^T A^-1 l: how much lamp k's own value decides the fit (1: entirely).
      const float leverage = m_xx * x * x + m_yy * y * y + m_zz * z * z +
                             2.0f * (m_xy * x * y + m_xz * x * z + m_yz * y * z);
      const float by_others = v - (v - predicted) / (1.0f - leverage);
      const float ratio = v / by_others;
      const float excess = v - by_others;
      const std::int32_t constrained = in_fit & !(leverage > 0.99f) & (by_others > 0.0f);
      const bool darker = (constrained & (ratio < darkest_ratio)) != 0;
      darkest_ratio = darker ? ratio : darkest_ratio;
      darkest_deficit = darker ? -excess : darkest_deficit;
      darkest = darker ? k : darkest;
      const bool brighter = (constrained & (ratio > limits.highlight_ratio) &
                             (excess > min_excess) & (excess > glint_excess)) != 0;
      glint_excess = brighter ? excess : glint_excess;
      glint = brighter ? k : glint;
    }
    // The glint when it is farther off in units of light than the darkest
    // lamp, else the darkest (by ratio, as without glints), else the glint.
    const bool glint_first = glint >= 0 && (darkest < 0 || glint_excess > darkest_deficit);
    const std::int32_t departure = glint_first ? glint : darkest;
    b.worst[i] = first_grazing >= 0 ? first_grazing : departure;
  }
}

void finish_fits(PixelBatch& b) {
  const int n = b.size;
  for (int i = 0; i < n; ++i) {
    const std::uint32_t used = b.used[i];
    const float gx = b.gx[i], gy = b.gy[i], gz = b.gz[i];
    float sum = 0.0f;
    float lamps = 0.0f;
#pragma GCC unroll 8
    for (int k = 0; k < kMaxLamps; ++k) {
      // An unused lamp's error is weighted to an exact 0 (a select would be
      // sunk into a branch, which stops the vectoriser); a used lamp's is
      // unchanged. Finite wherever the fit is ok.
      const float w = static_cast<float>(lamp_in(used, k));
      const float error =
          w * (b.value[k][i] - (b.lx[k][i] * gx + b.ly[k][i] * gy + b.lz[k][i] * gz));
      sum += error * error;
      lamps += w;
    }
    const float rho = norm_of(gx, gy, gz);
    b.albedo[i] = rho;
    b.residual[i] = __builtin_sqrtf(sum / lamps) / rho;
    b.nx[i] = gx / rho;
    b.ny[i] = gy / rho;
    b.nz[i] = gz / rho;
  }
}

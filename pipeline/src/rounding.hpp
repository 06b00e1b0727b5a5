#pragma once

// std::lround (round half away from zero) without the library call, which
// showed in profiles of the per-pixel loops. x - trunc(x) is exact in double
// for any pixel coordinate, so the result is std::lround's.

namespace horizon::pipeline::detail {

inline int round_half_away(double x) {
  const int t = static_cast<int>(x);
  const double frac = x - t;
  if (frac >= 0.5)
    return t + 1;
  if (frac <= -0.5)
    return t - 1;
  return t;
}

}  // namespace horizon::pipeline::detail

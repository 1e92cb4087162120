#include "macro/tools/tool.hpp"

#include <algorithm>

namespace wovenform::macro {

double profile_value(Profile p, double s) {
  s = std::clamp(s, 0.0, 1.0);
  if (p == Profile::linear) return s;
  return s * s * s * (10 - 15 * s + 6 * s * s);
}

}  // namespace wovenform::macro

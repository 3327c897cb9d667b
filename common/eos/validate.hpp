#pragma once
// Boundary checks shared by the eos sources: one message format, naming field and range.
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace adh::eos::detail {

inline std::string fmt(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// Closed interval [lo, hi]; NaN fails every comparison and so is rejected too.
inline void require_in(const char* field, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi))
    throw std::invalid_argument(std::string(field) + " must be in [" + fmt(lo) + ", " + fmt(hi) +
                                "], got " + fmt(v));
}

// Half-open interval (lo, hi].
inline void require_in_open_lo(const char* field, double v, double lo, double hi) {
  if (!(v > lo && v <= hi))
    throw std::invalid_argument(std::string(field) + " must be in (" + fmt(lo) + ", " + fmt(hi) +
                                "], got " + fmt(v));
}

inline void require_int_in(const char* field, long v, long lo, long hi) {
  if (v < lo || v > hi)
    throw std::invalid_argument(std::string(field) + " must be in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "], got " + std::to_string(v));
}

inline void require_finite(const char* field, double v) {
  if (!std::isfinite(v))
    throw std::invalid_argument(std::string(field) + " must be finite, got " + fmt(v));
}

}  // namespace adh::eos::detail

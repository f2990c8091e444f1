// Forward-mode dual numbers: a value and one directional derivative. A model written once as
// a template over its scalar type gives, evaluated with Dual, the exact directional derivative
// J * seed in a single pass (no step size, no truncation error).
#pragma once

#include <cmath>

namespace qsscontrol {

struct Dual {
  double value = 0.0;
  double deriv = 0.0;

  constexpr Dual() = default;
  // Implicit from double: constants in a templated model become Duals with zero derivative.
  constexpr Dual(double v) : value(v) {}  // NOLINT(google-explicit-constructor)
  constexpr Dual(double v, double d) : value(v), deriv(d) {}

  constexpr Dual& operator+=(const Dual& b) {
    value += b.value;
    deriv += b.deriv;
    return *this;
  }
  constexpr Dual& operator-=(const Dual& b) {
    value -= b.value;
    deriv -= b.deriv;
    return *this;
  }
  constexpr Dual& operator*=(const Dual& b) {
    deriv = deriv * b.value + value * b.deriv;
    value *= b.value;
    return *this;
  }
  constexpr Dual& operator/=(const Dual& b) {
    // (a/b)' = (a' - (a/b) b') / b: one division fewer than the quotient rule, and the value
    // part is the very same IEEE division as the double code path.
    value /= b.value;
    deriv = (deriv - value * b.deriv) / b.value;
    return *this;
  }
};

constexpr Dual operator+(const Dual& a) { return a; }
constexpr Dual operator-(const Dual& a) { return {-a.value, -a.deriv}; }

constexpr Dual operator+(Dual a, const Dual& b) { return a += b; }
constexpr Dual operator-(Dual a, const Dual& b) { return a -= b; }
constexpr Dual operator*(Dual a, const Dual& b) { return a *= b; }
constexpr Dual operator/(Dual a, const Dual& b) { return a /= b; }

// Mixed forms skip the zero-derivative arithmetic of an implicit conversion.
constexpr Dual operator+(const Dual& a, double b) { return {a.value + b, a.deriv}; }
constexpr Dual operator+(double a, const Dual& b) { return {a + b.value, b.deriv}; }
constexpr Dual operator-(const Dual& a, double b) { return {a.value - b, a.deriv}; }
constexpr Dual operator-(double a, const Dual& b) { return {a - b.value, -b.deriv}; }
constexpr Dual operator*(const Dual& a, double b) { return {a.value * b, a.deriv * b}; }
constexpr Dual operator*(double a, const Dual& b) { return {a * b.value, a * b.deriv}; }
constexpr Dual operator/(const Dual& a, double b) { return {a.value / b, a.deriv / b}; }
constexpr Dual operator/(double a, const Dual& b) {
  const double q = a / b.value;
  return {q, -q * b.deriv / b.value};
}

// Comparisons look at the value only, so branches in a templated model take the same path for
// Dual as for double and the derivative is that of the branch taken.
constexpr bool operator==(const Dual& a, const Dual& b) { return a.value == b.value; }
constexpr bool operator!=(const Dual& a, const Dual& b) { return a.value != b.value; }
constexpr bool operator<(const Dual& a, const Dual& b) { return a.value < b.value; }
constexpr bool operator>(const Dual& a, const Dual& b) { return a.value > b.value; }
constexpr bool operator<=(const Dual& a, const Dual& b) { return a.value <= b.value; }
constexpr bool operator>=(const Dual& a, const Dual& b) { return a.value >= b.value; }
constexpr bool operator==(const Dual& a, double b) { return a.value == b; }
constexpr bool operator!=(const Dual& a, double b) { return a.value != b; }
constexpr bool operator<(const Dual& a, double b) { return a.value < b; }
constexpr bool operator>(const Dual& a, double b) { return a.value > b; }
constexpr bool operator<=(const Dual& a, double b) { return a.value <= b; }
constexpr bool operator>=(const Dual& a, double b) { return a.value >= b; }
constexpr bool operator==(double a, const Dual& b) { return a == b.value; }
constexpr bool operator!=(double a, const Dual& b) { return a != b.value; }
constexpr bool operator<(double a, const Dual& b) { return a < b.value; }
constexpr bool operator>(double a, const Dual& b) { return a > b.value; }
constexpr bool operator<=(double a, const Dual& b) { return a <= b.value; }
constexpr bool operator>=(double a, const Dual& b) { return a >= b.value; }

inline Dual sqrt(const Dual& a) {
  const double s = std::sqrt(a.value);
  // A zero direction stays zero even at sqrt(0), where d/2s would give 0/0 = NaN for an
  // expression that does not depend on the seeded variable at all.
  return {s, a.deriv == 0.0 ? 0.0 : a.deriv / (2.0 * s)};
}
inline Dual sin(const Dual& a) { return {std::sin(a.value), std::cos(a.value) * a.deriv}; }
inline Dual cos(const Dual& a) { return {std::cos(a.value), -std::sin(a.value) * a.deriv}; }
inline Dual tan(const Dual& a) {
  const double t = std::tan(a.value);
  return {t, (1.0 + t * t) * a.deriv};
}
// At 0 the subgradient 0 is used: |a| has no derivative there.
inline Dual abs(const Dual& a) {
  if (a.value > 0.0) return a;
  if (a.value < 0.0) return -a;
  return {0.0, 0.0};
}

// The value of a scalar that may be a Dual, for branches and error messages in templated code.
constexpr double value_of(double a) { return a; }
constexpr double value_of(const Dual& a) { return a.value; }
constexpr double deriv_of(double) { return 0.0; }
constexpr double deriv_of(const Dual& a) { return a.deriv; }

}  // namespace qsscontrol

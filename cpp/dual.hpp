// Forward-mode dual numbers: a value and K directional derivatives. A model written once as a
// template over its scalar type gives, evaluated with Duals<K>, the exact products J s_1 ..
// J s_K with K seed directions in a single pass (no step size, no truncation error), the value
// part being f itself.
#pragma once

#include <array>
#include <type_traits>
#include <cmath>

namespace qsscontrol {

template <int K>
struct Duals {
  using Tangents = std::array<double, K>;
  double value = 0.0;
  Tangents d{};

  constexpr Duals() = default;
  // Implicit from double: constants in a templated model become Duals with zero derivatives.
  constexpr Duals(double v) : value(v) {}  // NOLINT(google-explicit-constructor)
  constexpr Duals(double v, const Tangents& t) : value(v), d(t) {}

  // The derivative along the only direction, for K = 1.
  constexpr double deriv() const { return d[0]; }
  constexpr bool is_constant() const {
    for (double t : d)
      if (t != 0.0) return false;
    return true;
  }
  // value v and tangents factor * a.d: the chain rule for a function with derivative factor.
  static constexpr Duals chain(double v, double factor, const Duals& a) {
    Duals out(v);
    for (int k = 0; k < K; ++k) out.d[k] = factor * a.d[k];
    return out;
  }

  constexpr Duals& operator+=(const Duals& b) {
    value += b.value;
    for (int k = 0; k < K; ++k) d[k] += b.d[k];
    return *this;
  }
  constexpr Duals& operator-=(const Duals& b) {
    value -= b.value;
    for (int k = 0; k < K; ++k) d[k] -= b.d[k];
    return *this;
  }
  constexpr Duals& operator*=(const Duals& b) {
    for (int k = 0; k < K; ++k) d[k] = d[k] * b.value + value * b.d[k];
    value *= b.value;
    return *this;
  }
  constexpr Duals& operator/=(const Duals& b) {
    // (a/b)' = (a' - (a/b) b') / b: one division fewer than the quotient rule, and the value
    // part is the very same IEEE division as the double code path.
    value /= b.value;
    for (int k = 0; k < K; ++k) d[k] = (d[k] - value * b.d[k]) / b.value;
    return *this;
  }
};

using Dual = Duals<1>;

template <int K> constexpr Duals<K> operator+(const Duals<K>& a) { return a; }
template <int K> constexpr Duals<K> operator-(const Duals<K>& a) { return Duals<K>::chain(-a.value, -1.0, a); }

template <int K> constexpr Duals<K> operator+(Duals<K> a, const Duals<K>& b) { return a += b; }
template <int K> constexpr Duals<K> operator-(Duals<K> a, const Duals<K>& b) { return a -= b; }
template <int K> constexpr Duals<K> operator*(Duals<K> a, const Duals<K>& b) { return a *= b; }
template <int K> constexpr Duals<K> operator/(Duals<K> a, const Duals<K>& b) { return a /= b; }

// Mixed forms skip the zero-derivative arithmetic of an implicit conversion.
template <int K> constexpr Duals<K> operator+(Duals<K> a, double b) { a.value += b; return a; }
template <int K> constexpr Duals<K> operator+(double a, Duals<K> b) { b.value += a; return b; }
template <int K> constexpr Duals<K> operator-(Duals<K> a, double b) { a.value -= b; return a; }
template <int K> constexpr Duals<K> operator-(double a, const Duals<K>& b) { return Duals<K>::chain(a - b.value, -1.0, b); }
template <int K> constexpr Duals<K> operator*(const Duals<K>& a, double b) { return Duals<K>::chain(a.value * b, b, a); }
template <int K> constexpr Duals<K> operator*(double a, const Duals<K>& b) { return Duals<K>::chain(a * b.value, a, b); }
template <int K> constexpr Duals<K> operator/(Duals<K> a, double b) {
  a.value /= b;
  for (double& t : a.d) t /= b;
  return a;
}
template <int K> constexpr Duals<K> operator/(double a, const Duals<K>& b) {
  const double q = a / b.value;
  return Duals<K>::chain(q, -q / b.value, b);
}

// Comparisons look at the value only, so branches in a templated model take the same path as
// for double and the derivatives are those of the branch taken.
#define QSSCONTROL_DUAL_COMPARISON(op)                                                                      \
  template <int K> constexpr bool operator op(const Duals<K>& a, const Duals<K>& b) { return a.value op b.value; } \
  template <int K> constexpr bool operator op(const Duals<K>& a, double b) { return a.value op b; }                \
  template <int K> constexpr bool operator op(double a, const Duals<K>& b) { return a op b.value; }
QSSCONTROL_DUAL_COMPARISON(==)
QSSCONTROL_DUAL_COMPARISON(!=)
QSSCONTROL_DUAL_COMPARISON(<)
QSSCONTROL_DUAL_COMPARISON(>)
QSSCONTROL_DUAL_COMPARISON(<=)
QSSCONTROL_DUAL_COMPARISON(>=)
#undef QSSCONTROL_DUAL_COMPARISON

template <int K>
inline Duals<K> sqrt(const Duals<K>& a) {
  const double s = std::sqrt(a.value);
  // A zero direction stays zero even at sqrt(0), where d/2s would give 0/0 = NaN for an
  // expression that does not depend on the seeded variable at all.
  Duals<K> out(s);
  for (int k = 0; k < K; ++k) out.d[k] = a.d[k] == 0.0 ? 0.0 : a.d[k] / (2.0 * s);
  return out;
}
template <int K> inline Duals<K> sin(const Duals<K>& a) { return Duals<K>::chain(std::sin(a.value), std::cos(a.value), a); }
template <int K> inline Duals<K> cos(const Duals<K>& a) { return Duals<K>::chain(std::cos(a.value), -std::sin(a.value), a); }
template <int K> inline Duals<K> tan(const Duals<K>& a) {
  const double t = std::tan(a.value);
  return Duals<K>::chain(t, 1.0 + t * t, a);
}
// At 0 the subgradient 0 is used: |a| has no derivative there.
template <int K> inline Duals<K> abs(const Duals<K>& a) {
  if (a.value > 0.0) return a;
  if (a.value < 0.0) return -a;
  return Duals<K>(0.0);
}

// The value of a scalar that may be a dual number, for branches and error messages.
constexpr double value_of(double a) { return a; }
template <int K> constexpr double value_of(const Duals<K>& a) { return a.value; }

template <class T> struct is_dual : std::false_type {};
template <int K> struct is_dual<Duals<K>> : std::true_type {};

// The lane-compressed form of the integrator event's pass (dual_plant::input_columns_pass): the
// state is seeded +0 in every input lane, so a quantity of the state alone holds the same bits
// in all of them (the same formulas on the same operands). It is carried as a Duals<3> [state
// column, zdot, the shared input lane] and widened to the pass's Duals<W> [state column, zdot,
// the W - 2 inputs] where it meets an input; per lane the arithmetic is that of a Duals<W> pass.
template <class T> constexpr int kLanes = 0;  // the lanes a dual type carries; 0 for double
template <int K> constexpr int kLanes<Duals<K>> = K;
template <int W>
constexpr Duals<W> widen(const Duals<3>& a) {
  Duals<W> out(a.value);
  out.d[0] = a.d[0];
  out.d[1] = a.d[1];
  for (int k = 2; k < W; ++k) out.d[k] = a.d[2];
  return out;
}
// a as the type TU of the input-dependent quantities (the identity when TX is TU).
template <class TU, class TX>
constexpr TU lift(const TX& a) {
  if constexpr (std::is_same_v<TU, TX>)
    return a;
  else
    return widen<kLanes<TU>>(a);
}
#define QSSCONTROL_LANE_COMPRESSED(op)                                                       \
  template <int W, std::enable_if_t<(W > 3), int> = 0>                                       \
  constexpr Duals<W> operator op(const Duals<3>& a, const Duals<W>& b) { return widen<W>(a) op b; } \
  template <int W, std::enable_if_t<(W > 3), int> = 0>                                       \
  constexpr Duals<W> operator op(const Duals<W>& a, const Duals<3>& b) { return a op widen<W>(b); }
QSSCONTROL_LANE_COMPRESSED(+)
QSSCONTROL_LANE_COMPRESSED(-)
QSSCONTROL_LANE_COMPRESSED(*)
QSSCONTROL_LANE_COMPRESSED(/)
#undef QSSCONTROL_LANE_COMPRESSED

}  // namespace qsscontrol

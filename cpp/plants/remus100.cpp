#include "plants/remus100.hpp"
#include "simd.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <iomanip>
#include <iterator>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "dual.hpp"
#include "plants/dual_plant.hpp"

namespace qsscontrol {

namespace {

constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------
// Parameters of remus100.m and its helpers (MSS commit 736a3d1, see docs/remus100.md). Each
// expression is written in the order the toolbox evaluates it, so the doubles agree with
// Octave's to the last bit or two.

constexpr double kLength = 1.6;     // L_auv (m)
constexpr double kDiameter = 0.19;  // D_auv (m)
constexpr double kRhoModel = 1026.0;  // remus100.m, imlay61.m, forceLiftDrag.m
constexpr double kRhoHull = 1025.0;   // spheroid.m (rigid-body mass) and crossFlowDrag.m
constexpr double kPlanform = 0.7 * kLength * kDiameter;  // S: 70 % of the rectangle L x D
constexpr double kSemiAxisA = 1.0096 * kLength / 2.0;    // spheroid semi-axes, scaled so that
constexpr double kSemiAxisB = 1.0096 * kDiameter / 2.0;  // m = 31.9 kg
constexpr double kR44 = 0.3;                             // added roll inertia A44 = r44 Ix
constexpr double kRbG[3] = {0.0, 0.0, 0.02};             // CG w.r.t. CO (m)
constexpr double kRbB[3] = {0.0, 0.0, 0.0};              // CB w.r.t. CO (m)

// Propeller (Allen et al. 2000): linear KT(Ja), KQ(Ja) between Ja = 0 and Ja_max.
constexpr double kPropDiameter = 0.14;
constexpr double kThrustDeduction = 0.1;
constexpr double kWakeFactor = 0.944;  // Va = 0.944 U
constexpr double kJaMax = 0.6632;
constexpr double kKT0 = 0.4566, kKQ0 = 0.0700, kKTmax = 0.1798, kKQmax = 0.0312;
constexpr double kRollMomentScale = 10.0;  // tau(4) = K_prop / 10 ("to match experiments")

// Fins: one rudder and a pair of stern planes, both at x = -a.
constexpr double kFinArea = 0.00665;
constexpr double kRudderLift = 0.5, kRudderArea = 2.0 * kFinArea;
constexpr double kSternLift = 0.7, kSternArea = 2.0 * kFinArea;
constexpr double kFinX = -kSemiAxisA;  // x_r = x_s = -a

// Low-speed linear damping (Dmtrx.m): time constants and relative damping ratios.
constexpr double kT1 = 20.0, kT2 = 20.0, kT6 = 1.0, kZeta4 = 0.3, kZeta5 = 0.8;
constexpr double kSurgeFade = 3.0;  // D(1,1) exp(-3 U_g)

// Lift and drag of the hull (forceLiftDrag.m, coeffLiftDrag.m with sigma = 0).
constexpr double kCd = 0.42;
constexpr double kOswald = 0.3;  // e
// Cross-flow strips (crossFlowDrag.m, the 'cylinder' model): nodes -L/2 : L/20 : L/2.
constexpr int kStrips = 21;
constexpr double kStripWidth = kLength / 20.0;

// cylinderDrag.m: 2-D drag coefficient over Reynolds number, and the finite-length factor
// kappa over L/B below (subcritical) and above (supercritical) Re = 2e5.
constexpr int kCdPoints = 28;
constexpr double kCdRe[kCdPoints] = {
    10211.0405297256, 15543.5423211490, 24434.8681540938, 35719.8807222993, 60880.7508493947,
    86174.7436190610, 118086.431856986, 149262.255516420, 214708.876786124, 230940.445891927,
    271581.385758833, 297098.185911873, 325252.018159382, 361942.848517458, 409798.156149477,
    475302.392082697, 524734.960427919, 578921.928291835, 638292.879987135, 744046.366191920,
    853237.628592033, 1068685.70450627, 1393381.37138896, 1831850.38455424, 2258395.50114555,
    2899011.91287642, 3663279.03082383, 4937305.49552761};
constexpr double kCdValue[kCdPoints] = {
    1.20769, 1.20369, 1.20823, 1.21060, 1.21093, 1.20901, 1.21134, 1.21148, 1.21171, 1.20109,
    1.16918, 1.11163, 1.00926, 0.89411, 0.70855, 0.53155, 0.40785, 0.32683, 0.28422, 0.29711,
    0.32280, 0.38909, 0.47033, 0.53878, 0.58372, 0.62868, 0.64803, 0.67808};
constexpr int kKappaPoints = 7;
constexpr double kKappaAspect[kKappaPoints] = {2, 5, 10, 20, 40, 50, 100};
constexpr double kKappaSub[kKappaPoints] = {0.58, 0.62, 0.68, 0.74, 0.82, 0.87, 0.98};
constexpr double kKappaSuper[kKappaPoints] = {0.80, 0.80, 0.82, 0.90, 0.98, 0.99, 1.00};
constexpr double kCriticalRe = 2e5;

const char* const kStateNames[Remus100::kStates] = {"u", "v", "w", "p", "q", "r",
                                                     "x", "y", "z", "phi", "theta", "psi"};
const char* const kStateUnits[Remus100::kStates] = {"m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s",
                                                     "m", "m", "m", "rad", "rad", "rad"};
const char* const kInputNames[Remus100::kInputs] = {"delta_r", "delta_s", "n"};
const char* const kInputUnits[Remus100::kInputs] = {"rad", "rad", "rpm"};

double deg2rad(double deg) { return deg * (kPi / 180.0); }

// Octave's interp1 (linear) inside the table: s (y_{i+1} - y_i) + y_i, s the position in the
// interval x_i <= xi < x_{i+1}; the last interval is closed.
double interp_linear(const double* xs, const double* ys, int count, double xi) {
  int i = static_cast<int>(std::upper_bound(xs, xs + count, xi) - xs) - 1;
  i = std::clamp(i, 0, count - 2);
  const double s = (xi - xs[i]) / (xs[i + 1] - xs[i]);
  return s * (ys[i + 1] - ys[i]) + ys[i];
}

// Everything that depends on the parameters only, computed once.
struct Constants {
  double g_mu;       // gravity at 63.446827 deg latitude (gravity.m)
  double mass;       // rigid-body mass m = MRB(1,1), rho = 1025
  double weight;     // W = B = m g_mu
  double inertia[3];  // Ix, Iy, Iz of the rigid body
  double added[6];    // diagonal of MA (imlay61.m, rho = 1026)
  Remus100::MassMatrix M;
  Eigen::LLT<Remus100::MassMatrix> M_llt;  // Octave solves M \ b by Cholesky (M is SPD)
  double damping[6];  // diagonal of D (Dmtrx.m) before the surge fade
  double CD_0, AR, CL_alpha;
  double rho_d4, rho_d5;  // rho D_prop^4, rho D_prop^5 of the propeller terms
  double strip_x[kStrips];
  double kappa_sub, kappa_super;
};

Constants make_constants() {
  Constants c{};
  const double mu = deg2rad(63.446827);  // latitude of Trondheim
  const double s2 = std::sin(mu) * std::sin(mu);
  c.g_mu = 9.7803253359 * (1.0 + 0.001931850400 * s2) / std::sqrt(1.0 - 0.006694384442 * s2);

  const double a = kSemiAxisA, b = kSemiAxisB;
  // spheroid.m: rigid-body mass and inertia of a prolate spheroid at rho = 1025.
  const double m = 4.0 / 3.0 * kPi * kRhoHull * a * (b * b);
  c.mass = m;
  c.inertia[0] = (2.0 / 5.0) * m * (b * b);
  c.inertia[1] = (1.0 / 5.0) * m * (a * a + b * b);
  c.inertia[2] = c.inertia[1];
  Remus100::MassMatrix mrb_cg = Remus100::MassMatrix::Zero();
  for (int i = 0; i < 3; ++i) mrb_cg(i, i) = m;
  for (int i = 0; i < 3; ++i) mrb_cg(3 + i, 3 + i) = c.inertia[i];
  // H = [I S(r_bG)'; 0 I]; MRB = H' MRB_CG H.
  Remus100::MassMatrix H = Remus100::MassMatrix::Identity();
  const double* r = kRbG;
  const double S[3][3] = {{0.0, -r[2], r[1]}, {r[2], 0.0, -r[0]}, {-r[1], r[0], 0.0}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) H(i, 3 + j) = S[j][i];
  const Remus100::MassMatrix mrb = H.transpose() * mrb_cg * H;

  // imlay61.m: added mass of the spheroid at rho = 1026.
  const double ma = 4.0 / 3.0 * kPi * kRhoModel * a * (b * b);
  const double ix_a = (2.0 / 5.0) * ma * (b * b);
  const double iy_a = (1.0 / 5.0) * ma * (a * a + b * b);
  const double e = std::sqrt(1.0 - (b / a) * (b / a));
  const double e2 = e * e, e3 = std::pow(e, 3), e4 = std::pow(e, 4);
  const double lg = std::log((1.0 + e) / (1.0 - e));
  const double alpha_0 = (2.0 * (1.0 - e2) / e3) * (0.5 * lg - e);
  const double beta_0 = 1.0 / e2 - (1.0 - e2) / (2.0 * e3) * lg;
  const double k1 = alpha_0 / (2.0 - alpha_0);
  const double k2 = beta_0 / (2.0 - beta_0);
  const double k_prime =
      e4 * (beta_0 - alpha_0) / ((2.0 - e2) * (2.0 * e2 - (2.0 - e2) * (beta_0 - alpha_0)));
  const double added[6] = {ma * k1, ma * k2, ma * k2, kR44 * ix_a, k_prime * iy_a, k_prime * iy_a};
  std::copy(std::begin(added), std::end(added), c.added);

  c.M = mrb;
  for (int i = 0; i < 6; ++i) c.M(i, i) += added[i];
  c.M_llt.compute(c.M);
  c.weight = m * c.g_mu;

  // Dmtrx.m for a submerged vehicle: T3 = T2; w4, w5 from the metacentric height zG - zB.
  const double bg = kRbG[2] - kRbB[2];
  const double w4 = std::sqrt(c.weight * bg / c.M(3, 3));
  const double w5 = std::sqrt(c.weight * bg / c.M(4, 4));
  c.damping[0] = c.M(0, 0) / kT1;
  c.damping[1] = c.M(1, 1) / kT2;
  c.damping[2] = c.M(2, 2) / kT2;
  c.damping[3] = c.M(3, 3) * 2.0 * kZeta4 * w4;
  c.damping[4] = c.M(4, 4) * 2.0 * kZeta5 * w5;
  c.damping[5] = c.M(5, 5) / kT6;

  // Parasitic drag referred to S, and coeffLiftDrag.m's lift slope with span b = D_auv.
  c.CD_0 = kCd * kPi * (b * b) / kPlanform;
  c.AR = (kDiameter * kDiameter) / kPlanform;
  c.CL_alpha = kPi * c.AR / (1.0 + std::sqrt(1.0 + (c.AR / 2.0) * (c.AR / 2.0)));

  // The colon range's elements are base + k step, the last one clamped to the limit.
  for (int k = 0; k < kStrips - 1; ++k) c.strip_x[k] = -kLength / 2.0 + k * kStripWidth;
  c.strip_x[kStrips - 1] = kLength / 2.0;

  c.rho_d4 = kRhoModel * std::pow(kPropDiameter, 4);
  c.rho_d5 = kRhoModel * std::pow(kPropDiameter, 5);

  const double aspect = kLength / kDiameter;
  c.kappa_sub = interp_linear(kKappaAspect, kKappaSub, kKappaPoints, aspect);
  c.kappa_super = interp_linear(kKappaAspect, kKappaSuper, kKappaPoints, aspect);
  return c;
}

const Constants& constants() {
  static const Constants c = make_constants();
  return c;
}

// ---------------------------------------------------------------------------------------------
// Error paths: out of line so that the hot path carries no string formatting.

std::string format(double value) {
  std::ostringstream s;
  s << std::setprecision(17) << value;
  return s.str();
}
std::string format_short(double value) {
  std::ostringstream s;
  s << value;
  return s.str();
}

[[noreturn]] [[gnu::noinline, gnu::cold]] void throw_pitch_singular(double theta) {
  throw ModelDomainError("Remus100: Euler kinematics singular at theta = +-pi/2: theta = " +
                         format(theta) + " rad, |cos(theta)| = " +
                         format_short(std::abs(std::cos(theta))) + " < " +
                         format_short(Remus100::kMinCosPitch));
}

[[noreturn]] [[gnu::noinline, gnu::cold]] void throw_surge_fade_complex(double u, double v) {
  throw ModelDomainError("Remus100: u + v^2 = " + format(u + v * v) + " < 0 (u = " + format(u) +
                         " m/s, v = " + format(v) +
                         " m/s): remus100.m's surge damping fades as exp(-3 sqrt(u^1 + v^2)), "
                         "which is complex there");
}

[[noreturn]] [[gnu::noinline, gnu::cold]] void throw_surge_fade_kink(double u, double v) {
  throw ModelDomainError("Remus100: u + v^2 = 0 (u = " + format(u) + " m/s, v = " + format(v) +
                         " m/s): the surge damping factor exp(-3 sqrt(u + v^2)) has no derivative "
                         "there");
}

[[noreturn]] [[gnu::noinline, gnu::cold]] void throw_attack_undefined(double v_r) {
  throw ModelDomainError(
      "Remus100: relative surge and heave speeds u_r = w_r = 0 (v_r = " + format(v_r) +
      " m/s): the angle of attack atan2(w_r, u_r) and the lift and drag have no derivative there");
}

[[noreturn]] [[gnu::noinline, gnu::cold]] void throw_non_finite(const double* x, const double* u,
                                                                const std::string& quantity,
                                                                double value) {
  for (int i = 0; i < Remus100::kStates; ++i)
    if (!std::isfinite(x[i]))
      throw ModelDomainError(std::string("Remus100: state ") + kStateNames[i] + " = " +
                             format(x[i]) + " is not finite");
  for (int i = 0; i < Remus100::kInputs; ++i)
    if (!std::isfinite(u[i]))
      throw ModelDomainError(std::string("Remus100: input ") + kInputNames[i] + " = " +
                             format(u[i]) + " is not finite");
  throw ModelDomainError("Remus100: " + quantity + " = " + format(value) +
                         " is not finite for finite state and input");
}

std::string rate_name(int i) { return std::string(kStateNames[i]) + "dot"; }

// ---------------------------------------------------------------------------------------------
// Scalar helpers for double and Duals<K> that dual.hpp does not have.

inline double exp_of(double a) { return std::exp(a); }
template <int K>
Duals<K> exp_of(const Duals<K>& a) {
  const double e = std::exp(a.value);
  return Duals<K>::chain(e, e, a);
}

// atan2 with derivative (x dy - y dx) / (x^2 + y^2); the caller rules out x = y = 0 for duals
// that carry a tangent.
inline double atan2_of(double y, double x) { return std::atan2(y, x); }
template <int K>
Duals<K> atan2_of(const Duals<K>& y, const Duals<K>& x) {
  Duals<K> out(std::atan2(y.value, x.value));
  const double r2 = x.value * x.value + y.value * y.value;
  if (r2 == 0.0) return out;  // both constant here (checked by the caller): derivative 0
  for (int k = 0; k < K; ++k) out.d[k] = (x.value * y.d[k] - y.value * x.d[k]) / r2;
  return out;
}

inline bool has_tangent(double) { return false; }
template <int K>
bool has_tangent(const Duals<K>& a) {
  return !a.is_constant();
}

// sat.m: min(max(x, -x_max), x_max). At the limit itself the input keeps its derivative.
template <class T>
T sat(const T& a, double limit) {
  if (a > limit) return T(limit);
  if (a < -limit) return T(-limit);
  return a;
}

// Cd_2D of cylinderDrag.m from the cross-flow speed sqrt(v_r^2 + w_r^2): piecewise linear in
// Re inside the table, constant outside it, times kappa (which jumps at Re = 2e5).
template <class T>
T crossflow_coefficient(const T& v_r, const T& w_r) {
  using std::sqrt;
  const Constants& c = constants();
  const double speed = std::sqrt(value_of(v_r * v_r + w_r * w_r));
  const double re = speed * kLength * 1e6;
  const double kappa = re < kCriticalRe ? c.kappa_sub : c.kappa_super;
  if (re < kCdRe[0]) return T(kCdValue[0] * kappa);
  if (re > kCdRe[kCdPoints - 1]) return T(kCdValue[kCdPoints - 1] * kappa);
  // Inside the table the speed is at least 0.0064 m/s, so its derivative is finite.
  const T re_t = sqrt(v_r * v_r + w_r * w_r) * kLength * 1e6;
  int i = static_cast<int>(std::upper_bound(kCdRe, kCdRe + kCdPoints, re) - kCdRe) - 1;
  i = std::clamp(i, 0, kCdPoints - 2);
  const T s = (re_t - kCdRe[i]) / (kCdRe[i + 1] - kCdRe[i]);
  return (s * (kCdValue[i + 1] - kCdValue[i]) + kCdValue[i]) * kappa;
}

// Solves M y = b for the value part and for every tangent (M is constant, so the tangents of
// y are M^-1 times those of b).
void solve_mass(const double* b, double* y) {
  Eigen::Matrix<double, 6, 1> rhs;
  for (int i = 0; i < 6; ++i) rhs[i] = b[i];
  const Eigen::Matrix<double, 6, 1> sol = constants().M_llt.solve(rhs);
  for (int i = 0; i < 6; ++i) y[i] = sol[i];
}
template <int K>
void solve_mass(const Duals<K>* b, Duals<K>* y) {
  // The value part by the very same solve as the double path, so f agrees bit for bit.
  double value_b[6], value_y[6];
  for (int i = 0; i < 6; ++i) value_b[i] = b[i].value;
  solve_mass(value_b, value_y);
  Eigen::Matrix<double, 6, K> rhs;
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < K; ++k) rhs(i, k) = b[i].d[k];
  const Eigen::Matrix<double, 6, K> sol = constants().M_llt.solve(rhs);
  for (int i = 0; i < 6; ++i) {
    y[i].value = value_y[i];
    for (int k = 0; k < K; ++k) y[i].d[k] = sol(i, k);
  }
}

struct Current {
  double speed, direction, vertical;
};

// The right-hand side of M (nudot - Dnu_c) = tau + tau_liftdrag + tau_crossflow - C nu_r -
// D nu_r - g, and Dnu_c. Branches compare values only, so the dual derivative is that of the
// branch taken. TX: the scalar type of the states and of what depends on them alone, TU: of
// the inputs and of what they enter (the same type except in the lane-compressed pass).
template <class TX, class TU>
void body_forces(const Current& current, const TX* x, const TU* ui, TU* rhs, TX* dnu_c) {
  using std::abs;
  using std::cos;
  using std::sin;
  using std::sqrt;
  using T = TX;
  const Constants& c = constants();
  const T& u = x[Remus100::kU];
  const T& v = x[Remus100::kV];
  const T& w = x[Remus100::kW];
  const T& p = x[Remus100::kP];
  const T& q = x[Remus100::kQ];
  const T& r = x[Remus100::kR];
  const T& psi = x[Remus100::kPsi];

  const TU delta_r = sat(ui[Remus100::kRudder], Remus100::kPlaneLimit);
  const TU delta_s = sat(ui[Remus100::kSternPlanes], Remus100::kPlaneLimit);
  const TU n_p = sat(ui[Remus100::kShaftSpeed], Remus100::kShaftSpeedLimit) / 60.0;  // rps

  // The current in BODY (horizontal part rotated by psi only, as the toolbox does) and the
  // rotating-frame term Dnu_c = [r v_c, -r u_c, 0, 0, 0, 0].
  T u_c(0.0), v_c(0.0);
  if (current.speed != 0.0) {
    u_c = current.speed * cos(current.direction - psi);
    v_c = current.speed * sin(current.direction - psi);
  }
  dnu_c[0] = r * v_c;
  dnu_c[1] = -r * u_c;
  const T u_r = u - u_c;
  const T v_r = v - v_c;
  const T w_r = w - current.vertical;

  if (is_dual<T>::value && u_r == 0.0 && w_r == 0.0 && (has_tangent(u_r) || has_tangent(w_r)))
    throw_attack_undefined(value_of(v_r));
  const T alpha = atan2_of(w_r, u_r);
  const T U_r2 = u_r * u_r + v_r * v_r + w_r * w_r;  // U_r^2
  const T U = sqrt(u * u + v * v + w * w);          // speed over ground, for the propeller

  // Propeller: thrust and roll moment, linear in Ja for forward thrust only.
  const double rho = kRhoModel;
  TU X_prop, K_prop;
  if (n_p > 0.0) {
    const T Va = kWakeFactor * U;
    X_prop = c.rho_d4 *
             (kKT0 * abs(n_p) * n_p + (kKTmax - kKT0) / kJaMax * (Va / kPropDiameter) * abs(n_p));
    K_prop = c.rho_d5 *
             (kKQ0 * abs(n_p) * n_p + (kKQmax - kKQ0) / kJaMax * (Va / kPropDiameter) * abs(n_p));
  } else {
    X_prop = c.rho_d4 * kKT0 * abs(n_p) * n_p;  // reverse thrust (braking)
    K_prop = c.rho_d5 * kKQ0 * abs(n_p) * n_p;
  }

  // Fins: drag and lift from the horizontal (rudder) and vertical (stern) relative speeds.
  const T U_rh2 = u_r * u_r + v_r * v_r;
  const T U_rv2 = u_r * u_r + w_r * w_r;
  const TU X_r = -0.5 * rho * U_rh2 * kRudderArea * kRudderLift * delta_r * delta_r;
  const TU X_s = -0.5 * rho * U_rv2 * kSternArea * kSternLift * delta_s * delta_s;
  const TU Y_r = -0.5 * rho * U_rh2 * kRudderArea * kRudderLift * delta_r;
  const TU Z_s = -0.5 * rho * U_rv2 * kSternArea * kSternLift * delta_s;
  TU tau[6];
  tau[0] = (1.0 - kThrustDeduction) * X_prop + X_r + X_s;
  tau[1] = Y_r;
  tau[2] = Z_s;
  tau[3] = K_prop / kRollMomentScale;
  tau[4] = -kFinX * Z_s;
  tau[5] = kFinX * Y_r;

  // Hull lift and drag in the x-z plane (sigma = 0: CL linear in alpha).
  const T CL = c.CL_alpha * alpha;
  const T CD = c.CD_0 + CL * CL / (kPi * kOswald * c.AR);
  const T F_drag = 0.5 * rho * U_r2 * kPlanform * CD;
  const T F_lift = 0.5 * rho * U_r2 * kPlanform * CL;
  const T c_alpha = cos(alpha), s_alpha = sin(alpha);
  const T liftdrag_X = c_alpha * (-F_drag) - s_alpha * (-F_lift);
  const T liftdrag_Z = s_alpha * (-F_drag) + c_alpha * (-F_lift);

  // Cross-flow drag summed over 21 strips of width L/20 (rho = 1025, draft T = D_auv).
  const T Cd_2D = crossflow_coefficient(v_r, w_r);
  const T strip_factor = 0.5 * kRhoHull * kDiameter * Cd_2D;
  T Yh(0.0), Zh(0.0), Mh(0.0), Nh(0.0);
  for (int k = 0; k < kStrips; ++k) {
    const double xL = c.strip_x[k];
    const T vh = v_r + xL * r;
    const T wv = w_r + xL * q;
    const T U_h = abs(vh) * vh;
    const T U_v = abs(wv) * wv;
    Yh -= strip_factor * U_h * kStripWidth;
    Zh -= strip_factor * U_v * kStripWidth;
    Mh -= strip_factor * xL * U_v * kStripWidth;
    Nh -= strip_factor * xL * U_h * kStripWidth;
  }

  // C nu_r with C = CRB(omega) + CA(nu_r). CRB = H' [m S(w) 0; 0 -S(Ig w)] H:
  // top = m w x (v1 + w x r_bG), bottom = r_bG x top + w x (Ig w).
  const T v1[3] = {u_r, v_r, w_r};
  const T om[3] = {p, q, r};
  const double* rg = kRbG;
  const T wxr[3] = {om[1] * rg[2] - om[2] * rg[1], om[2] * rg[0] - om[0] * rg[2],
                    om[0] * rg[1] - om[1] * rg[0]};
  const T y[3] = {v1[0] + wxr[0], v1[1] + wxr[1], v1[2] + wxr[2]};
  const double m = c.mass;
  const T top[3] = {m * (om[1] * y[2] - om[2] * y[1]), m * (om[2] * y[0] - om[0] * y[2]),
                    m * (om[0] * y[1] - om[1] * y[0])};
  const T Iw[3] = {c.inertia[0] * om[0], c.inertia[1] * om[1], c.inertia[2] * om[2]};
  T crb_nu[6];
  crb_nu[0] = top[0];
  crb_nu[1] = top[1];
  crb_nu[2] = top[2];
  crb_nu[3] = (rg[1] * top[2] - rg[2] * top[1]) + (om[1] * Iw[2] - om[2] * Iw[1]);
  crb_nu[4] = (rg[2] * top[0] - rg[0] * top[2]) + (om[2] * Iw[0] - om[0] * Iw[2]);
  crb_nu[5] = (rg[0] * top[1] - rg[1] * top[0]) + (om[0] * Iw[1] - om[1] * Iw[0]);
  // CA = m2c(MA, nu_r) = [0 -S(a); -S(a) -S(b)], a = MA11 v1, b = MA22 w, with the toolbox's
  // zeroed entries CA(1,5), CA(5,1), CA(1,6), CA(6,1), CA(2,6), CA(6,2), CA(3,5), CA(5,3).
  // What survives of CA nu_r:
  const T aa[3] = {c.added[0] * u_r, c.added[1] * v_r, c.added[2] * w_r};
  const T bb[3] = {c.added[3] * p, c.added[4] * q, c.added[5] * r};
  T ca_nu[6];
  ca_nu[0] = T(0.0);
  ca_nu[1] = -aa[2] * p;                                   // CA(2,4) p
  ca_nu[2] = aa[1] * p;                                    // CA(3,4) p
  ca_nu[3] = aa[2] * v_r - aa[1] * w_r + bb[2] * q - bb[1] * r;
  ca_nu[4] = -bb[2] * p + bb[0] * r;                       // CA(5,4) p + CA(5,6) r
  ca_nu[5] = bb[1] * p - bb[0] * q;                        // CA(6,4) p + CA(6,5) q

  // D nu_r, the surge term fading as exp(-3 U_g) with U_g = sqrt(u^1 + v^2) as written.
  const T ug2 = u + v * v;
  if (ug2 < 0.0) throw_surge_fade_complex(value_of(u), value_of(v));
  if (ug2 == 0.0 && has_tangent(ug2)) throw_surge_fade_kink(value_of(u), value_of(v));
  const T fade = exp_of(-kSurgeFade * sqrt(ug2));
  const T nu_r[6] = {u_r, v_r, w_r, p, q, r};
  T d_nu[6];
  d_nu[0] = (c.damping[0] * fade) * u_r;
  for (int i = 1; i < 6; ++i) d_nu[i] = c.damping[i] * nu_r[i];

  // Restoring forces gRvect.m with W = B: only the CG offset below the CB remains.
  const T s_phi = sin(x[Remus100::kPhi]), c_phi = cos(x[Remus100::kPhi]);
  const T s_th = sin(x[Remus100::kTheta]), c_th = cos(x[Remus100::kTheta]);
  const T R31 = -s_th, R32 = c_th * s_phi, R33 = c_th * c_phi;
  const double W = c.weight, B = c.weight;
  const double* rb = kRbB;
  T g[6];
  g[0] = -(W - B) * R31;
  g[1] = -(W - B) * R32;
  g[2] = -(W - B) * R33;
  g[3] = -(rg[1] * W - rb[1] * B) * R33 + (rg[2] * W - rb[2] * B) * R32;
  g[4] = -(rg[2] * W - rb[2] * B) * R31 + (rg[0] * W - rb[0] * B) * R33;
  g[5] = -(rg[0] * W - rb[0] * B) * R32 + (rg[1] * W - rb[1] * B) * R31;

  const T liftdrag[6] = {liftdrag_X, T(0.0), liftdrag_Z, T(0.0), T(0.0), T(0.0)};
  const T crossflow[6] = {T(0.0), Yh, Zh, T(0.0), Mh, Nh};
  for (int i = 0; i < 6; ++i)
    rhs[i] = tau[i] + liftdrag[i] + crossflow[i] - (crb_nu[i] + ca_nu[i]) - d_nu[i] - g[i];
}

template <class TX, class TU>
void evaluate_model(const Current& current, const TX* x, const TU* ui, TU* xdot) {
  using std::cos;
  using std::sin;
  using T = TX;
  // Written as !(>=) so that NaN falls through to the finiteness check, which names it.
  const double theta = value_of(x[Remus100::kTheta]);
  const double cos_theta = std::cos(theta);
  if (!(std::abs(cos_theta) >= Remus100::kMinCosPitch) && std::isfinite(theta))
    throw_pitch_singular(theta);

  TU rhs[6], accel[6];
  TX dnu_c[2];
  body_forces(current, x, ui, rhs, dnu_c);
  solve_mass(rhs, accel);
  xdot[0] = dnu_c[0] + accel[0];
  xdot[1] = dnu_c[1] + accel[1];
  for (int i = 2; i < 6; ++i) xdot[i] = accel[i];

  // Kinematics eulerang.m: positions R(Theta) nu_1, angles T(Theta) nu_2.
  const T& u = x[Remus100::kU];
  const T& v = x[Remus100::kV];
  const T& w = x[Remus100::kW];
  const T& p = x[Remus100::kP];
  const T& q = x[Remus100::kQ];
  const T& r = x[Remus100::kR];
  const T s_phi = sin(x[Remus100::kPhi]), c_phi = cos(x[Remus100::kPhi]);
  const T s_th = sin(x[Remus100::kTheta]), c_th = cos(x[Remus100::kTheta]);
  const T s_psi = sin(x[Remus100::kPsi]), c_psi = cos(x[Remus100::kPsi]);
  xdot[Remus100::kX] = lift<TU>(c_psi * c_th * u + (-s_psi * c_phi + c_psi * s_th * s_phi) * v +
                                 (s_psi * s_phi + c_psi * c_phi * s_th) * w);
  xdot[Remus100::kY] = lift<TU>(s_psi * c_th * u + (c_psi * c_phi + s_phi * s_th * s_psi) * v +
                                 (-c_psi * s_phi + s_th * s_psi * c_phi) * w);
  xdot[Remus100::kZ] = lift<TU>(-s_th * u + c_th * s_phi * v + c_th * c_phi * w);
  xdot[Remus100::kPhi] = lift<TU>(p + s_phi * s_th / c_th * q + c_phi * s_th / c_th * r);
  xdot[Remus100::kTheta] = lift<TU>(c_phi * q - s_phi * r);
  xdot[Remus100::kPsi] = lift<TU>(s_phi / c_th * q + c_phi / c_th * r);
}

}  // namespace

// ---------------------------------------------------------------------------------------------

Remus100::Remus100(double current_speed, double current_direction, double current_vertical)
    : current_speed_(current_speed),
      current_direction_(current_direction),
      current_vertical_(current_vertical) {
  const auto check = [](double value, const char* what) {
    if (!std::isfinite(value))
      throw std::invalid_argument(std::string("Remus100: ") + what + " = " + format(value) +
                                  " is not finite");
  };
  check(current_speed, "current_speed");
  check(current_direction, "current_direction");
  check(current_vertical, "current_vertical");
  if (current_speed < 0.0)
    throw std::invalid_argument("Remus100: current_speed = " + format(current_speed) +
                                " m/s is negative; give the direction instead");
}

std::vector<std::string> Remus100::state_names() const {
  return {std::begin(kStateNames), std::end(kStateNames)};
}
std::vector<std::string> Remus100::input_names() const {
  return {std::begin(kInputNames), std::end(kInputNames)};
}
std::vector<std::string> Remus100::state_units() const {
  return {std::begin(kStateUnits), std::end(kStateUnits)};
}
std::vector<std::string> Remus100::input_units() const {
  return {std::begin(kInputUnits), std::end(kInputUnits)};
}

Remus100::InputVector Remus100::saturation_lower() {
  InputVector v;
  v << -kPlaneLimit, -kPlaneLimit, -kShaftSpeedLimit;
  return v;
}
Remus100::InputVector Remus100::saturation_upper() {
  InputVector v;
  v << kPlaneLimit, kPlaneLimit, kShaftSpeedLimit;
  return v;
}

const Remus100::MassMatrix& Remus100::mass_matrix() { return constants().M; }

void Remus100::derivatives(const double* x, const double* u, double* xdot) const {
  const Current current{current_speed_, current_direction_, current_vertical_};
  evaluate_model(current, x, u, xdot);
  for (int i = 0; i < kStates; ++i)
    if (!std::isfinite(xdot[i])) throw_non_finite(x, u, rate_name(i), xdot[i]);
}

// The model as dual_plant.hpp's passes need it: DualPlant's overrides evaluate it (its passes
// of width 8 and the input columns compiled for AVX2 too, simd.hpp).
struct Remus100::DualModel {
  static constexpr int kStates = Remus100::kStates, kInputs = Remus100::kInputs;
  Current current;
  template <class TX, class TU>
  void evaluate(const TX* x, const TU* u, TU* xdot) const {
    evaluate_model(current, x, u, xdot);
  }
  [[noreturn]] void non_finite(const double* x, const double* u, const std::string& quantity, double value) const {
    throw_non_finite(x, u, quantity, value);
  }
  std::string rate_name(int i) const { return qsscontrol::rate_name(i); }
  std::string variable_name(int k) const { return k < kStates ? kStateNames[k] : kInputNames[k - kStates]; }
  const char* name() const { return "Remus100"; }
};

Remus100::DualModel Remus100::dual_model() const {
  return DualModel{{current_speed_, current_direction_, current_vertical_}};
}

template class DualPlant<Remus100>;

DependencyPattern Remus100::dependency_pattern() const {
  constexpr int z = kStates;  // offset of the inputs in z = [x; u]
  DependencyPattern pattern = DependencyPattern::Constant(kStates, kStates + kInputs, false);
  const auto set = [&](int row, std::initializer_list<int> cols) {
    for (int k : cols) pattern(row, k) = true;
  };
  // Which z_k enter each generalized force (derivation in docs/remus100.md). With W = B and
  // r_bG = [0 0 zG] only K and M see the attitude; n enters X and K (propeller), delta_r Y, N
  // and X (fin drag), delta_s Z, M and X. The relative velocity brings in psi if Vc != 0.
  const std::initializer_list<int> forces[6] = {
      {kU, kV, kW, kP, kQ, kR, z + kRudder, z + kSternPlanes, z + kShaftSpeed},  // X
      {kU, kV, kW, kP, kQ, kR, z + kRudder},                                     // Y
      {kU, kV, kW, kP, kQ, z + kSternPlanes},                                    // Z
      {kU, kV, kW, kP, kQ, kR, kPhi, kTheta, z + kShaftSpeed},                   // K
      {kU, kV, kW, kP, kQ, kR, kTheta, z + kSternPlanes},                        // M
      {kU, kV, kW, kP, kQ, kR, z + kRudder},                                     // N
  };
  // M couples surge with pitch and sway with roll through the CG offset (M(1,5), M(2,4)).
  const int coupled[6][2] = {{0, 4}, {1, 3}, {2, 2}, {1, 3}, {0, 4}, {5, 5}};
  for (int i = 0; i < 6; ++i)
    for (int f : coupled[i])
      for (int k : forces[f]) pattern(i, k) = true;
  if (current_speed_ != 0.0)
    for (int i = 0; i < 6; ++i) pattern(i, kPsi) = true;
  set(kU, {kR});  // Dnu_c = [r v_c, -r u_c, ...]: r is there already
  set(kX, {kU, kV, kW, kPhi, kTheta, kPsi});
  set(kY, {kU, kV, kW, kPhi, kTheta, kPsi});
  set(kZ, {kU, kV, kW, kPhi, kTheta});
  set(kPhi, {kP, kQ, kR, kPhi, kTheta});
  set(kTheta, {kQ, kR, kPhi});
  set(kPsi, {kQ, kR, kPhi, kTheta});
  return pattern;
}

Remus100::ForceVector Remus100::generalized_forces(const double* x, const double* u) const {
  const Current current{current_speed_, current_direction_, current_vertical_};
  const double theta = x[kTheta];
  if (!(std::abs(std::cos(theta)) >= kMinCosPitch) && std::isfinite(theta))
    throw_pitch_singular(theta);
  double rhs[6], dnu_c[2];
  body_forces(current, x, u, rhs, dnu_c);
  ForceVector out;
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(rhs[i])) throw_non_finite(x, u, std::string("force ") + "XYZKMN"[i], rhs[i]);
    out[i] = rhs[i];
  }
  return out;
}

std::vector<EnvelopeRule> Remus100::safe_envelope() const {
  const double inf = std::numeric_limits<double>::infinity();
  return {
      {kZ, 0.0, inf, "no surface breach: z >= 0 m (z is depth)"},
      {kTheta, -kSafePitch, kSafePitch, "pitch within +-40 deg"},
      {kPhi, -kSafeRoll, kSafeRoll, "roll within +-10 deg"},
      {kU, kSafeSurgeSpeed, inf, "surge speed above 0.3 m/s (the fins' authority)"},
  };
}

double Remus100::trim_rpm(double u, double psi) const {
  if (!std::isfinite(u)) throw std::invalid_argument("Remus100::trim_rpm: u is not finite");
  double x[kStates] = {};
  x[kU] = u;
  x[kPsi] = psi;
  double input[kInputs] = {};
  double xdot[kStates];
  auto surge_acceleration = [&](double n) {
    input[kShaftSpeed] = n;
    derivatives(x, input, xdot);
    return xdot[kU];
  };
  // The thrust grows with n on [0, 1525] at a given speed, so udot(n) has one sign change.
  double lo = 0.0, hi = kShaftSpeedLimit;
  if (surge_acceleration(hi) <= 0.0) return hi;
  if (surge_acceleration(lo) >= 0.0) return lo;
  while (true) {
    const double mid = 0.5 * (lo + hi);
    if (!(mid > lo && mid < hi)) break;  // adjacent doubles: the last bit
    (surge_acceleration(mid) < 0.0 ? lo : hi) = mid;
  }
  return hi;
}

double Remus100::top_speed() const {
  // trim_rpm(u) < 1525 holds below the top speed: bisect on u.
  double lo = 0.0, hi = 5.0;
  while (true) {
    const double mid = 0.5 * (lo + hi);
    if (!(mid > lo && mid < hi)) break;
    (trim_rpm(mid) < kShaftSpeedLimit ? lo : hi) = mid;
  }
  return lo;
}

namespace {

// The tuned baseline gains of this vehicle, over the laws' own defaults (pid_gain_table(),
// smc_gain_table()): pole placement on the exact linearisation at 1.5 m/s straight and level.
std::map<std::string, std::map<std::string, double>> remus100_baseline_gains() {
  return {
      // scripts/tuning/pid_design.py remus100 (pole placement at 1.5 m/s; docs/baselines.md)
      {"pid",
       {
           {"heading_kd", 0.5},
           {"nomoto_gain", 0.793331580879207},
           {"nomoto_time", 1.0000000000000107},
           {"rudder_sign", 1.0},
           {"depth_kp", 0.0625},
           {"depth_gradient_gain", 0.24},
           {"pitch_kp", 0.3224782764274054},
           {"pitch_kd", 0.23961832855866333},
           {"pitch_ki", 0.09004008709159005},
           {"stern_sign", -1.0},
       }},
      // scripts/tuning/smc_design.py remus100 (Healey-Lienard design at 1.5 m/s; docs/baselines.md)
      {"smc",
       {
           {"steering.k0", -0.5786044170387585},
           {"steering.k1", 0.34486013323400494},
           {"steering.k2", 0.0},
           {"steering.s0", 0.6789510874861886},
           {"steering.s1", 0.18697726793234465},
           {"steering.s2", 0.7099752968081905},
           {"steering.s_dot_b", 0.061088870196565295},
           {"steering.eta", 0.03},
           {"steering.phi", 0.1},
           {"steering.error_limit0", 0.0},
           {"steering.error_limit1", 0.0},
           {"steering.error_limit2", 0.3},
           {"diving.k0", -0.021177015068225974},
           {"diving.k1", 0.48446040583203137},
           {"diving.k2", 0.5329446238337591},
           {"diving.k3", 0.0},
           {"diving.s0", -0.1311709853971763},
           {"diving.s1", 0.6761880498679754},
           {"diving.s2", 0.717646898214581},
           {"diving.s3", -0.1026977277677995},
           {"diving.s_dot_b", -0.7283214816059018},
           {"diving.eta", 0.03},
           {"diving.phi", 0.1},
           {"diving.error_limit0", 0.0},
           {"diving.error_limit1", 0.0},
           {"diving.error_limit2", 0.0},
           {"diving.error_limit3", 3.0},
       }},
  };
}

}  // namespace

PlantDescriptor Remus100::descriptor() const {
  PlantDescriptor d;
  d.model = "remus100";
  // Scales as the NPS AUV's (1 m/s, 0.1 rad/s, 10 m, 1 rad): the two vehicles fly the same
  // speeds and manoeuvres.
  const double scales[kStates] = {1, 1, 1, 0.1, 0.1, 0.1, 10, 10, 10, 1, 1, 1};
  for (int i = 0; i < kStates; ++i) d.states.push_back({kStateNames[i], kStateUnits[i], scales[i], is_angle(i)});
  // The controller keeps n forward (0..1525 rpm); the model would also brake with n < 0.
  const double lower[kInputs] = {-kPlaneLimit, -kPlaneLimit, 0.0};
  const double upper[kInputs] = {kPlaneLimit, kPlaneLimit, kShaftSpeedLimit};
  for (int i = 0; i < kInputs; ++i)
    d.inputs.push_back({kInputNames[i], kInputUnits[i], lower[i], upper[i], kRateLimits[i], kPenalties[i],
                        -upper[i], upper[i]});  // remus100.m clips symmetrically
  char speeds[112];
  std::snprintf(speeds, sizeof speeds, "a surge speed in [%.1f, %.3f] m/s (1525 rpm sustains %.3f m/s here)",
                kSafeSurgeSpeed, top_speed(), top_speed());
  d.reference_ranges.push_back({kU, kSafeSurgeSpeed, top_speed(), speeds});
  for (const auto& range : depth_and_pitch_ranges(kZ, kTheta)) d.reference_ranges.push_back(range);
  d.safe_envelope = safe_envelope();
  d.roles = PlantRoles{kU, kPsi, kX, kY, kZ, kShaftSpeed};  // surge, heading, north, east, depth; thrust
  const Remus100 plant = *this;
  d.trim = [plant](const Vector& x) {
    if (x.size() != kStates) throw std::invalid_argument("Remus100 trim: the state needs 12 values");
    Vector u = Vector::Zero(kInputs);
    u[kShaftSpeed] = plant.trim_rpm(x[kU], x[kPsi]);
    return u;
  };
  // The propeller's torque rolls the vehicle (and sways it through the mass matrix): the trim
  // holds surge, heave, pitch and yaw, not roll.
  d.trimmed_states = {kU, kW, kQ, kR, kPhi, kTheta, kPsi};
  d.baseline_gains = remus100_baseline_gains();
  d.rigid_body = {{kU, kV, kW, kP, kQ, kR, kX, kY, kZ, kPhi, kTheta, kPsi}, mass_matrix().inverse()};
  return d;
}

}  // namespace qsscontrol

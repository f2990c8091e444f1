#include "plants/npsauv.hpp"
#include "simd.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <iomanip>
#include <iterator>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <type_traits>
#include <utility>

#include "dual.hpp"
#include "plants/dual_plant.hpp"

namespace qsscontrol {

namespace {

using Variant = NpsAuv::Variant;

constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------
// Constants of npsauv.m (MSS commit 796a98c); values and names as in the toolbox.
// Terms whose coefficient is zero for these values (W = B, xG = yG = 0, Kprop = ...) are kept
// so that the force equations read like the model description; they cost a few multiplies.

constexpr double L = 5.3;
constexpr double rho = 1000.0;
constexpr double r2 = rho * L * L / 2.0;
constexpr double r3 = rho * L * L * L / 2.0;
constexpr double r4 = rho * L * L * L * L / 2.0;
constexpr double r5 = rho * L * L * L * L * L / 2.0;

// The toolbox stores the mass nondimensionally and multiplies back wherever it needs kilograms.
constexpr double m_nd = 5454.54 / r3;
constexpr double mass = m_nd * r3;

constexpr double W = 53400.0, B = 53400.0;
constexpr double xG = 0.0, yG = 0.0, zG = 0.061;
constexpr double xB = 0.0, yB = 0.0, zB = 0.0;
constexpr double Ix = 2038.0, Iy = 13587.0, Iz = 13587.0;
constexpr double Ixy = -13.58, Iyz = -13.58, Ixz = -13.58;
constexpr double Cd0 = 0.00385;

// Surge
constexpr double Xpp = 7.0e-3, Xqq = -1.5e-2, Xrr = 4.0e-3, Xpr = 7.5e-4, Xwq = -2.0e-1;
constexpr double Xvp = -3.0e-3, Xvr = 2.0e-2, Xqds = 2.5e-2, Xqdb2 = -1.3e-3, Xrdr = -1.0e-3;
constexpr double Xvv = 5.3e-2, Xww = 1.7e-1, Xvdr = 1.7e-3, Xwds = 4.6e-2, Xwdb2 = 0.5e-2;
constexpr double Xdsds = -1.0e-2, Xdbdb2 = -4.0e-3, Xdrdr = -1.0e-2, Xqdsn = 2.0e-3;
constexpr double Xwdsn = 3.5e-3, Xdsdsn = -1.6e-3;
// Sway
constexpr double Ypq = 4.0e-3, Yqr = -6.5e-3, Yp = 3.0e-3, Yr = 3.0e-2, Yvq = 2.4e-2;
constexpr double Ywp = 2.3e-1, Ywr = -1.9e-2, Yv = -1.0e-1, Yvw = 6.8e-2, Ydr = 2.7e-2;
// Heave
constexpr double Zpp = 1.3e-4, Zpr = 6.7e-3, Zrr = -7.4e-3, Zq = -1.4e-1, Zvp = -4.8e-2;
constexpr double Zvr = 4.5e-2, Zw = -3.0e-1, Zvv = -6.8e-2, Zds = -7.3e-2, Zdb2 = -1.3e-2;
constexpr double Zqn = -2.9e-3, Zwn = -5.1e-3, Zdsn = -1.0e-2;
// Roll
constexpr double Kpq = -6.9e-5, Kqr = 1.7e-2, Kp = -1.1e-2, Kr = -8.4e-4, Kvq = -5.1e-3;
constexpr double Kwp = -1.3e-4, Kwr = 1.4e-2, Kv = 3.1e-3, Kvw = -1.9e-1, Kdb2 = 0.0;
constexpr double Kpn = -5.7e-4, Kprop = 0.0;
// Pitch
constexpr double Mpp = 5.3e-5, Mpr = 5.0e-3, Mrr = 2.9e-3, Muq = -6.8e-2, Mvp = 1.2e-3;
constexpr double Mvr = 1.7e-2, Muw = 1.0e-1, Mvv = -2.6e-2, Mds = -4.1e-2, Mdb2 = 3.5e-3;
constexpr double Mqn = -1.6e-3, Mwn = -2.9e-3, Mdsn = -5.2e-3;
// Yaw
constexpr double Npq = -2.1e-2, Nqr = 2.7e-3, Np = -8.4e-4, Nr = -1.6e-2, Nvq = -1.0e-2;
constexpr double Nwp = -1.7e-2, Nwr = 7.4e-3, Nv = -7.4e-3, Nvw = -2.7e-2, Ndr = -1.3e-2;
constexpr double Nprop = 0.0;

// Propulsion: Ct = kCt eta |eta|. Ct1 is Ct at eta = 1, written the same way so that at trim
// (eta == 1 exactly) the ratio in epsilon is exactly 1 and epsilon exactly 0.
constexpr double kAdvance = 0.012;
constexpr double kCt = 0.008 * L * L / 2.0;
constexpr double kCt1 = kCt * 1.0;
const double kEpsilonDenominator = std::sqrt(kCt1 + 1.0) - 1.0;

// Cross-flow strips: npsauv.m builds the nodes with the colon range -L/2 : L/10 : L/2, whose
// elements are base + k * step except the last, which is clamped to the limit. Every node gets
// the same weight L/10 (a Riemann sum over 11 nodes, not the trapezoidal rule).
constexpr int kCrossFlowNodes = 11;
constexpr double kStripWidth = L / 10.0;
struct NodeTable {
  double x[kCrossFlowNodes];
};
constexpr NodeTable make_nodes() {
  NodeTable t{};
  for (int k = 0; k < kCrossFlowNodes - 1; ++k) t.x[k] = -L / 2.0 + k * kStripWidth;
  t.x[kCrossFlowNodes - 1] = L / 2.0;
  return t;
}
constexpr NodeTable kNodes = make_nodes();
// The toolbox writes the sway coefficient as 0.5*0.6; that product is exactly the double 0.3.
constexpr double kSwayDrag = 0.5 * 0.6;
constexpr double kHeaveDrag = 0.6;

// npsauv.m's hard-coded, 4-digit-rounded inverse mass matrix. Used as given: solving with the
// exact mass matrix instead changes the accelerations by up to ~8e-5 (model doc section 8).
constexpr double kMinv[6][6] = {
    {1.662e-4, 1.846e-10, 1.303e-7, 3.726e-9, -1.132e-6, 7.320e-10},
    {1.846e-10, 1.052e-4, 3.843e-10, 9.638e-6, -3.340e-9, 2.368e-6},
    {1.303e-7, 3.843e-10, 4.315e-5, 7.757e-9, -2.357e-6, 1.524e-9},
    {3.726e-9, 9.638e-6, 7.757e-9, 2.431e-4, -6.742e-8, -7.740e-7},
    {-1.132e-6, -3.340e-9, -2.357e-6, -6.742e-8, 2.049e-5, -1.324e-8},
    {7.320e-10, 2.368e-6, 1.524e-9, -7.740e-7, -1.324e-8, 4.838e-5},
};

const char* const kStateNames[NpsAuv::kStates] = {"u", "v", "w", "p", "q", "r",
                                                   "x", "y", "z", "phi", "theta", "psi"};
const char* const kStateUnits[NpsAuv::kStates] = {"m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s",
                                                   "m", "m", "m", "rad", "rad", "rad"};
const char* const kInputNames[NpsAuv::kInputs] = {"delta_r", "delta_s", "delta_b",
                                                   "delta_bs", "delta_bp", "n"};
const char* const kInputUnits[NpsAuv::kInputs] = {"rad", "rad", "rad", "rad", "rad", "rpm"};

// ---------------------------------------------------------------------------------------------
// Error paths: out of line so that the hot path carries no string formatting.

// Offending values in full (they may differ from a threshold in the last digits only).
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

[[noreturn]] [[gnu::noinline, gnu::cold]] void throw_surge_singular(double u) {
  throw ModelDomainError("NpsAuv: surge speed u = " + format(u) +
                         " m/s is at the thrust model's singularity u = 0 (|u| < " +
                         format_short(NpsAuv::kMinSurgeSpeed) +
                         " m/s): eta = 0.012 n/u and sign(u) are undefined there");
}

[[noreturn]] [[gnu::noinline, gnu::cold]] void throw_pitch_singular(double theta) {
  throw ModelDomainError("NpsAuv: Euler kinematics singular at theta = +-pi/2: theta = " +
                         format(theta) + " rad, |cos(theta)| = " +
                         format_short(std::abs(std::cos(theta))) + " < " +
                         format_short(NpsAuv::kMinCosPitch));
}

[[noreturn]] [[gnu::noinline, gnu::cold]] void throw_complex_thrust(double n_rpm, double u,
                                                                    double eta, double ct) {
  throw ModelDomainError(
      "NpsAuv: propeller running strongly against the motion (n = " + format(n_rpm) +
      " rpm after saturation, u = " + format(u) + " m/s): eta = " + format(eta) +
      ", Ct + 1 = " + format(ct + 1.0) +
      " < 0, so the toolbox's thrust factor sqrt(Ct + 1) is complex (needs eta >= -" +
      format_short(std::sqrt(1.0 / kCt)) + ")");
}

[[noreturn]] [[gnu::noinline, gnu::cold]] void throw_crossflow_singular(double node, double v,
                                                                        double w, double q,
                                                                        double r) {
  throw ModelDomainError("NpsAuv: cross-flow speed Ucf(x_k) = 0 at the strip x_k = " +
                         format(node) + " m while (v, w) = (" + format(v) + ", " + format(w) +
                         ") m/s are not both zero (q = " + format(q) + ", r = " + format(r) +
                         " rad/s): the cross-flow drag is 0/0");
}

// quantity names what was not finite, e.g. "xdot[3] (pdot)".
[[noreturn]] [[gnu::noinline, gnu::cold]] void throw_non_finite(const double* x, const double* u,
                                                                const std::string& quantity,
                                                                double value) {
  for (int i = 0; i < NpsAuv::kStates; ++i)
    if (!std::isfinite(x[i]))
      throw ModelDomainError(std::string("NpsAuv: state ") + kStateNames[i] + " = " +
                             format(x[i]) + " is not finite");
  for (int i = 0; i < NpsAuv::kInputs; ++i)
    if (!std::isfinite(u[i]))
      throw ModelDomainError(std::string("NpsAuv: input ") + kInputNames[i] + " = " +
                             format(u[i]) + " is not finite");
  throw ModelDomainError("NpsAuv: " + quantity + " = " + format(value) +
                         " is not finite for finite state and input");
}

std::string rate_name(int i) { return std::string(kStateNames[i]) + "dot"; }

// ---------------------------------------------------------------------------------------------
// The model, written once for double and Dual. Branches compare values only, so the Dual
// derivative is the derivative of the branch taken.

template <class T>
T clip(const T& a, double limit) {
  if (a > limit) return T(limit);  // constant beyond the limit: derivative 0
  if (a < -limit) return T(-limit);
  return a;  // including exactly at the limit: the controller keeps its authority there
}

inline double sign(double a) { return a > 0.0 ? 1.0 : (a < 0.0 ? -1.0 : 0.0); }

template <class T>
struct CrossFlow {
  T Y{0.0}, Z{0.0}, M{0.0}, N{0.0};
};

template <class T>
CrossFlow<T> crossflow(Variant variant, const T& v, const T& w, const T& q, const T& r) {
  using std::sqrt;  // block scope, so double arguments never convert to Dual
  CrossFlow<T> out;
  // npsauv.m skips the drag when sqrt(v^2 + w^2) == 0 (even if q or r are not zero). Testing
  // the same squared sum keeps the toolbox's behaviour when v^2 + w^2 underflows.
  if (value_of(v * v + w * w) == 0.0) return out;
  T Cy(0.0), Cz(0.0), Cm(0.0), Cn(0.0);
  for (int k = 0; k < kCrossFlowNodes; ++k) {
    const double xk = kNodes.x[k];
    const T vl = v + xk * r;
    const T wl = w - xk * q;
    const T Ucf = sqrt(vl * vl + wl * wl);
    if (Ucf == 0.0)
      throw_crossflow_singular(xk, value_of(v), value_of(w), value_of(q), value_of(r));
    const T strip = kStripWidth * (kSwayDrag * vl * vl + kHeaveDrag * wl * wl) / Ucf;
    Cy += strip * vl;
    Cz += strip * wl;
    Cn += strip * vl * xk;
    if (variant == Variant::Toolbox)
      Cm += strip * (w + xk * q) * xk;  // npsauv.m's integrand, not the local wl
    else
      Cm += strip * wl * xk;
  }
  out.Y = -(rho / 2.0) * Cy;
  out.N = -(rho / 2.0) * Cn;
  if (variant == Variant::Toolbox) {
    out.Z = (rho / 2.0) * Cz;   // npsauv.m's sign: along the flow
    out.M = -(rho / 2.0) * Cm;  // with (w + x q)
  } else {
    // A strip's drag dZ = -(rho/2) D wl/Ucf dx opposes wl; its moment about the origin is
    // dM = -x dZ, as dN = x dY for the sway strips.
    out.Z = -(rho / 2.0) * Cz;
    out.M = (rho / 2.0) * Cm;
  }
  return out;
}

// LogicalK: the lanes of the pass the cross-flow belongs to, which choose the formula (a pass in
// the lane-compressed form of dual.hpp carries fewer lanes than it stands for).
template <int LogicalK, class T>
CrossFlow<T> crossflow_of(Variant variant, const T& v, const T& w, const T& q, const T& r) {
  if constexpr (is_dual<T>::value) {
    // Most Jacobian columns seed neither v, w, q nor r; the strip loop (11 square roots and
    // divisions) then runs on plain doubles, with the same values.
    if (v.is_constant() && w.is_constant() && q.is_constant() && r.is_constant()) {
      const CrossFlow<double> c = crossflow(variant, v.value, w.value, q.value, r.value);
      CrossFlow<T> out;
      out.Y = c.Y;
      out.Z = c.Z;
      out.M = c.M;
      out.N = c.N;
      return out;
    }
    constexpr int K = static_cast<int>(std::tuple_size<typename T::Tangents>::value);
    if constexpr (LogicalK > 4) {
      // The sums depend on four variables only: differentiate the strip loop along those four
      // and chain into the K seeds, so its cost does not grow with K.
      using D4 = Duals<4>;
      const CrossFlow<D4> c = crossflow(variant, D4(v.value, {1, 0, 0, 0}), D4(w.value, {0, 1, 0, 0}),
                                        D4(q.value, {0, 0, 1, 0}), D4(r.value, {0, 0, 0, 1}));
      auto chain = [&](const D4& part) {
        T out(part.value);
        for (int j = 0; j < K; ++j)
          out.d[j] = part.d[0] * v.d[j] + part.d[1] * w.d[j] + part.d[2] * q.d[j] + part.d[3] * r.d[j];
        return out;
      };
      CrossFlow<T> out;
      out.Y = chain(c.Y);
      out.Z = chain(c.Z);
      out.M = chain(c.M);
      out.N = chain(c.N);
      return out;
    }
  }
  return crossflow(variant, v, w, q, r);
}

// The lanes of a scalar type: K for Duals<K>, 0 for double.

template <class T>
struct Attitude {
  T s_phi, c_phi, s_theta, c_theta, t_theta, s_psi, c_psi;
};

inline Attitude<double> attitude(double phi, double theta, double psi) {
  return {std::sin(phi), std::cos(phi), std::sin(theta), std::cos(theta), std::tan(theta),
          std::sin(psi), std::cos(psi)};
}

inline Attitude<double> attitude(const double* x) {
  return attitude(x[NpsAuv::kPhi], x[NpsAuv::kTheta], x[NpsAuv::kPsi]);
}

// Same values as for double; each sine and cosine is computed once and reused for the
// derivatives (Dual's sin and cos would each call both).
template <int K>
inline Attitude<Duals<K>> attitude(const Duals<K>* x) {
  using D = Duals<K>;
  const D& phi = x[NpsAuv::kPhi];
  const D& theta = x[NpsAuv::kTheta];
  const D& psi = x[NpsAuv::kPsi];
  const Attitude<double> a = attitude(phi.value, theta.value, psi.value);
  return {D::chain(a.s_phi, a.c_phi, phi),
          D::chain(a.c_phi, -a.s_phi, phi),
          D::chain(a.s_theta, a.c_theta, theta),
          D::chain(a.c_theta, -a.s_theta, theta),
          D::chain(a.t_theta, 1.0 + a.t_theta * a.t_theta, theta),
          D::chain(a.s_psi, a.c_psi, psi),
          D::chain(a.c_psi, -a.s_psi, psi)};
}

// tau = [X, Y, Z, K, M, N]; ui in the paper's order.
// TX: the scalar type of the states, TU: of the inputs and of what depends on them (the same
// type except in the lane-compressed pass).
template <class TX, class TU>
void body_forces(Variant variant, const TX* x, const TU* ui, const Attitude<TX>& a, TU* tau) {
  using std::abs;
  using std::sqrt;
  using T = TU;
  const TX& u = x[NpsAuv::kU];
  const TX& v = x[NpsAuv::kV];
  const TX& w = x[NpsAuv::kW];
  const TX& p = x[NpsAuv::kP];
  const TX& q = x[NpsAuv::kQ];
  const TX& r = x[NpsAuv::kR];
  if (!(std::abs(value_of(u)) >= NpsAuv::kMinSurgeSpeed) && std::isfinite(value_of(u)))
    throw_surge_singular(value_of(u));

  // Named by role, so the swap from the paper's order (bs before bp) to the toolbox's
  // (bp before bs) happens here and nowhere else.
  const T dr = clip(ui[NpsAuv::kRudder], NpsAuv::kPlaneLimit);
  const T ds = clip(ui[NpsAuv::kSternPlanes], NpsAuv::kPlaneLimit);
  const T db = clip(ui[NpsAuv::kBowPlanesTopBottom], NpsAuv::kPlaneLimit);
  const T dbs = clip(ui[NpsAuv::kBowPlaneStarboard], NpsAuv::kPlaneLimit);
  const T dbp = clip(ui[NpsAuv::kBowPlanePort], NpsAuv::kPlaneLimit);
  const T n = clip(ui[NpsAuv::kShaftSpeed], NpsAuv::kShaftSpeedLimit);

  const T n_rad = n * 2.0 * kPi / 60.0;  // rpm -> rad/s, evaluated left to right as in Octave
  const T eta = kAdvance * n_rad / u;
  const T eta_abs_eta = eta * abs(eta);
  const T Xprop = Cd0 * (eta_abs_eta - 1.0);
  const T Ct = kCt * eta_abs_eta;
  if (Ct + 1.0 < 0.0) throw_complex_thrust(value_of(n), value_of(u), value_of(eta), value_of(Ct));
  const T epsilon = -1.0 + (sign(value_of(n_rad)) / sign(value_of(u))) * (sqrt(Ct + 1.0) - 1.0) /
                               kEpsilonDenominator;

  const CrossFlow<TX> cf = crossflow_of<kLanes<TU>>(variant, v, w, q, r);

  const TX& s_phi = a.s_phi;
  const TX& c_phi = a.c_phi;
  const TX& s_theta = a.s_theta;
  const TX& c_theta = a.c_theta;

  const T tau1 = r3 * (Xrdr * u * r * dr + (Xqds * ds + Xqdb2 * dbp + Xqdb2 * dbs) * u * q) +
                 r2 * (Xvdr * u * v * dr + (Xwds * ds + Xwdb2 * dbs + Xwdb2 * dbp) * u * w +
                       (Xdsds * ds * ds + Xdbdb2 * db * db + Xdrdr * dr * dr) * u * u) +
                 r3 * Xqdsn * u * q * ds * epsilon +
                 r2 * (Xwdsn * u * w * ds + Xdsdsn * u * u * ds * ds) * epsilon +
                 r2 * u * u * Xprop;
  tau[0] = r3 * ((m_nd + Xvr) * v * r + (Xwq - m_nd) * w * q + Xvp * v * p) +
           r4 * ((m_nd * xG / L + Xqq) * q * q + (m_nd * xG / L + Xrr) * r * r -
                 (m_nd * yG / L) * p * q + (Xpr - m_nd * zG / L) * p * r + Xpp * p * p) +
           r2 * (Xvv * v * v + Xww * w * w) - (W - B) * s_theta + tau1;

  tau[1] = r2 * (Yv * u * v + Yvw * v * w) +
           r3 * (Yp * u * p + Yr * u * r + Yvq * v * q + Ywp * w * p + Ywr * w * r) +
           r4 * (Ypq * p * q + Yqr * q * r) + (W - B) * c_theta * s_phi -
           mass * (u * r - w * p + xG * p * q - yG * (p * p + r * r) + zG * q * r) +
           r2 * Ydr * u * u * dr + cf.Y;

  const T tau3 = r2 * u * u * (Zds * ds + Zdb2 * dbs + Zdb2 * dbp) + r3 * Zqn * u * q * epsilon +
                 r2 * (Zwn * u * w + Zdsn * u * u * ds) * epsilon;
  tau[2] = r2 * (Zw * w * u + Zvv * v * v) + r3 * (Zq * u * q + Zvp * v * p + Zvr * v * r) +
           r4 * (Zpp * p * p + Zpr * p * r + Zrr * r * r) + (W - B) * c_theta * c_phi -
           mass * (v * p - u * q + xG * p * r + yG * q * r - zG * (p * p + q * q)) + tau3 + cf.Z;

  const T tau4 = r4 * Kpn * u * p * epsilon + r3 * u * u * u * Kprop +
                 r3 * u * u * (Kdb2 * dbp + Kdb2 * dbs);
  tau[3] = r3 * (Kv * u * v + Kvw * v * w) +
           r4 * (Kp * u * p + Kr * u * r + Kvq * v * q + Kwp * w * p + Kwr * w * r) +
           r5 * (Kpq * p * q + Kqr * q * r) + (Iy - Iz) * q * r - Ixy * p * r -
           (r * r - q * q) * Iyz + Ixz * p * q -
           mass * (yG * (v * p - u * q) - zG * (u * r - w * p)) +
           (yG * W - yB * B) * c_phi * c_theta - (zG * W - zB * B) * c_theta * s_phi + tau4;

  const T tau5 = r4 * Mqn * u * q * epsilon + r3 * (Mwn * w * u + Mdsn * u * u * ds) * epsilon +
                 r3 * u * u * (Mds * ds + Mdb2 * dbp + Mdb2 * dbs);
  tau[4] = r3 * (Muw * u * w + Mvv * v * v) + r4 * (Muq * u * q + Mvp * v * p + Mvr * v * r) +
           r5 * (Mpp * p * p + Mpr * p * r + Mrr * r * r) - (xG * W - xB * B) * c_phi * c_theta -
           (zG * W - zB * B) * s_theta + (Iz - Ix) * p * r + Ixy * q * r - Iyz * p * q -
           (p * p - r * r) * Ixz + mass * (xG * (v * p - u * q) - zG * (w * q - v * r)) + tau5 +
           cf.M;

  tau[5] = r3 * (Nv * u * v + Nvw * v * w) +
           r4 * (Np * u * p + Nr * u * r + Nvq * v * q + Nwp * w * p + Nwr * w * r) +
           r5 * (Npq * p * q + Nqr * q * r) + (xG * W - xB * B) * s_phi * c_theta +
           (yG * W - yB * B) * s_theta + (Ix - Iy) * p * q + (p * p - q * q) * Ixy + Iyz * p * r -
           Ixz * q * r - mass * (xG * (u * r - w * p) - yG * (w * q - v * r)) +
           r3 * u * u * Nprop + r3 * u * u * Ndr * dr + cf.N;
}

// The NED velocity of the water; all zero: no current (npsauv.m's code path, bit for bit).
struct Current {
  double north = 0.0, east = 0.0, down = 0.0;
  bool none() const { return north == 0.0 && east == 0.0 && down == 0.0; }
};

template <class TX, class TU>
void evaluate_model(Variant variant, const Current& current, const TX* x, const TU* ui, TU* xdot) {
  using T = TX;
  const Attitude<T> a = attitude(x);
  // Written as !(>=) so that NaN falls through to the finiteness check, which names it.
  const double theta = value_of(x[NpsAuv::kTheta]);
  if (!(std::abs(value_of(a.c_theta)) >= NpsAuv::kMinCosPitch) && std::isfinite(theta))
    throw_pitch_singular(theta);

  TU tau[6];
  // nu_c = R^T v_c (R: body to NED, whose rows the kinematics below use); zero without current.
  T uc(0.0), vc(0.0), wc(0.0);
  if (current.none()) {
    body_forces(variant, x, ui, a, tau);
  } else {
    uc = a.c_psi * a.c_theta * current.north + a.s_psi * a.c_theta * current.east - a.s_theta * current.down;
    vc = (a.c_psi * a.s_theta * a.s_phi - a.s_psi * a.c_phi) * current.north +
         (a.c_phi * a.c_psi + a.s_phi * a.s_theta * a.s_psi) * current.east + a.c_theta * a.s_phi * current.down;
    wc = (a.s_psi * a.s_phi + a.c_psi * a.c_phi * a.s_theta) * current.north +
         (a.c_phi * a.s_theta * a.s_psi - a.c_psi * a.s_phi) * current.east + a.c_phi * a.c_theta * current.down;
    // The forces of npsauv.m at nu_r = nu - nu_c, hydrodynamic and rigid-body terms alike: for
    // an irrotational current constant in NED, M_RB nudot + C_RB(nu) nu = M_RB nudot_r +
    // C_RB(nu_r) nu_r (Fossen 2021, Property 10.1, with C_RB independent of the linear velocity;
    // the vector C_RB(nu) nu is the same in every parametrisation), so the toolbox's equation
    // M nudot_r = tau(nu_r) holds in relative velocities.
    T xr[NpsAuv::kStates];
    for (int i = 0; i < NpsAuv::kStates; ++i) xr[i] = x[i];
    xr[NpsAuv::kU] = x[NpsAuv::kU] - uc;
    xr[NpsAuv::kV] = x[NpsAuv::kV] - vc;
    xr[NpsAuv::kW] = x[NpsAuv::kW] - wc;
    body_forces(variant, xr, ui, a, tau);
  }
  for (int i = 0; i < 6; ++i) {
    const double* m = kMinv[i];
    xdot[i] = m[0] * tau[0] + m[1] * tau[1] + m[2] * tau[2] + m[3] * tau[3] + m[4] * tau[4] +
              m[5] * tau[5];
  }
  if (!current.none()) {
    // nudot = nudot_r + d(nu_c)/dt with d(nu_c)/dt = -omega x nu_c = nu_c x omega (v_c is
    // constant in NED, the body frame turns).
    const T& p = x[NpsAuv::kP];
    const T& q = x[NpsAuv::kQ];
    const T& r = x[NpsAuv::kR];
    xdot[NpsAuv::kU] += lift<TU>(vc * r - wc * q);
    xdot[NpsAuv::kV] += lift<TU>(wc * p - uc * r);
    xdot[NpsAuv::kW] += lift<TU>(uc * q - vc * p);
  }

  const T& u = x[NpsAuv::kU];
  const T& v = x[NpsAuv::kV];
  const T& w = x[NpsAuv::kW];
  const T& p = x[NpsAuv::kP];
  const T& q = x[NpsAuv::kQ];
  const T& r = x[NpsAuv::kR];
  const T& s_phi = a.s_phi;
  const T& c_phi = a.c_phi;
  const T& s_theta = a.s_theta;
  const T& c_theta = a.c_theta;
  const T& t_theta = a.t_theta;
  const T& s_psi = a.s_psi;
  const T& c_psi = a.c_psi;
  xdot[NpsAuv::kX] = lift<TU>(c_psi * c_theta * u + (c_psi * s_theta * s_phi - s_psi * c_phi) * v +
                               (s_psi * s_phi + c_psi * c_phi * s_theta) * w);
  xdot[NpsAuv::kY] = lift<TU>(s_psi * c_theta * u + (c_phi * c_psi + s_phi * s_theta * s_psi) * v +
                               (c_phi * s_theta * s_psi - c_psi * s_phi) * w);
  xdot[NpsAuv::kZ] = lift<TU>(-s_theta * u + c_theta * s_phi * v + c_phi * c_theta * w);
  xdot[NpsAuv::kPhi] = lift<TU>(p + s_phi * t_theta * q + c_phi * t_theta * r);
  xdot[NpsAuv::kTheta] = lift<TU>(c_phi * q - s_phi * r);
  xdot[NpsAuv::kPsi] = lift<TU>(s_phi / c_theta * q + c_phi / c_theta * r);
}

}  // namespace

// ---------------------------------------------------------------------------------------------

NpsAuv::NpsAuv(Variant variant) : variant_(variant) {}
NpsAuv::NpsAuv(const std::string& variant_name) : variant_(variant_from_name(variant_name)) {}
NpsAuv::NpsAuv(Variant variant, double current_speed, double current_direction, double current_vertical)
    : variant_(variant),
      current_speed_(current_speed),
      current_direction_(current_direction),
      current_vertical_(current_vertical) {
  if (!(current_speed >= 0.0) || !std::isfinite(current_speed))
    throw std::invalid_argument("NpsAuv: current_speed must be finite and >= 0, got " + format(current_speed));
  if (!std::isfinite(current_direction))
    throw std::invalid_argument("NpsAuv: current_direction must be finite, got " + format(current_direction));
  if (!std::isfinite(current_vertical))
    throw std::invalid_argument("NpsAuv: current_vertical must be finite, got " + format(current_vertical));
  // Vc = 0 gives exactly zero components (cos and sin times 0), so a zero current takes the
  // toolbox's code path.
  current_ned_[0] = current_speed * std::cos(current_direction);
  current_ned_[1] = current_speed * std::sin(current_direction);
  current_ned_[2] = current_vertical;
}
NpsAuv::NpsAuv(const std::string& variant_name, double current_speed, double current_direction,
               double current_vertical)
    : NpsAuv(variant_from_name(variant_name), current_speed, current_direction, current_vertical) {}

namespace {
Current water(const double* ned) { return {ned[0], ned[1], ned[2]}; }
}  // namespace

std::string NpsAuv::variant_name(Variant variant) {
  switch (variant) {
    case Variant::Toolbox:
      return "toolbox";
    case Variant::CorrectedCrossFlow:
      return "corrected_crossflow";
  }
  throw std::invalid_argument("NpsAuv: unknown variant value " +
                              std::to_string(static_cast<int>(variant)));
}

std::vector<std::string> NpsAuv::variant_names() { return {"toolbox", "corrected_crossflow"}; }

NpsAuv::Variant NpsAuv::variant_from_name(const std::string& name) {
  if (name == "toolbox") return Variant::Toolbox;
  if (name == "corrected_crossflow") return Variant::CorrectedCrossFlow;
  std::string valid;
  for (const std::string& v : variant_names()) valid += (valid.empty() ? "'" : ", '") + v + "'";
  throw std::invalid_argument("NpsAuv: unknown variant '" + name + "'; valid variants: " + valid);
}

std::vector<std::string> NpsAuv::state_names() const {
  return {std::begin(kStateNames), std::end(kStateNames)};
}
std::vector<std::string> NpsAuv::input_names() const {
  return {std::begin(kInputNames), std::end(kInputNames)};
}
std::vector<std::string> NpsAuv::state_units() const {
  return {std::begin(kStateUnits), std::end(kStateUnits)};
}
std::vector<std::string> NpsAuv::input_units() const {
  return {std::begin(kInputUnits), std::end(kInputUnits)};
}

std::vector<EnvelopeRule> NpsAuv::safe_envelope() const {
  const double inf = std::numeric_limits<double>::infinity();
  return {
      {kZ, 0.0, inf, "no surface breach: z >= 0 m (z is depth)"},
      {kTheta, -kSafePitch, kSafePitch, "pitch within +-40 deg"},
      {kPhi, -kSafeRoll, kSafeRoll, "roll within +-10 deg"},
      {kU, kSafeSurgeSpeed, inf, "surge speed above 0.3 m/s (the planes' authority)"},
  };
}

NpsAuv::InputVector NpsAuv::input_lower() {
  InputVector v;
  v << -kPlaneLimit, -kPlaneLimit, -kPlaneLimit, -kPlaneLimit, -kPlaneLimit, 0.0;
  return v;
}
NpsAuv::InputVector NpsAuv::input_upper() {
  InputVector v;
  v << kPlaneLimit, kPlaneLimit, kPlaneLimit, kPlaneLimit, kPlaneLimit, kShaftSpeedLimit;
  return v;
}
NpsAuv::InputVector NpsAuv::saturation_lower() {
  InputVector v;
  v << -kPlaneLimit, -kPlaneLimit, -kPlaneLimit, -kPlaneLimit, -kPlaneLimit, -kShaftSpeedLimit;
  return v;
}
NpsAuv::InputVector NpsAuv::saturation_upper() { return input_upper(); }

NpsAuv::InputVector NpsAuv::inputs_to_toolbox_order(const InputVector& paper_order) {
  InputVector t = paper_order;
  std::swap(t[kBowPlaneStarboard], t[kBowPlanePort]);
  return t;
}
NpsAuv::InputVector NpsAuv::inputs_from_toolbox_order(const InputVector& toolbox_order) {
  InputVector p = toolbox_order;
  std::swap(p[kBowPlaneStarboard], p[kBowPlanePort]);
  return p;
}

const NpsAuv::MassMatrix& NpsAuv::inverse_mass_matrix() {
  static const MassMatrix minv = [] {
    MassMatrix m;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) m(i, j) = kMinv[i][j];
    return m;
  }();
  return minv;
}

NpsAuv::StateVector NpsAuv::state_scales() {
  StateVector scales;
  scales << 1, 1, 1, 0.1, 0.1, 0.1, 10, 10, 10, 1, 1, 1;
  return scales;
}

NpsAuv::StateVector NpsAuv::default_dq_min(double dq_rel) {
  if (!(dq_rel > 0.0) || !std::isfinite(dq_rel))
    throw std::invalid_argument("NpsAuv::default_dq_min: dq_rel must be finite and > 0, got " + std::to_string(dq_rel));
  return 1e-3 * dq_rel * state_scales();
}

void NpsAuv::derivatives(const double* x, const double* u, double* xdot) const {
  evaluate_model(variant_, water(current_ned_), x, u, xdot);
  for (int i = 0; i < kStates; ++i)
    if (!std::isfinite(xdot[i])) throw_non_finite(x, u, rate_name(i), xdot[i]);
}

// The model as dual_plant.hpp's passes need it: DualPlant's overrides evaluate it (its passes
// of width 8 and the input columns compiled for AVX2 too, simd.hpp).
struct NpsAuv::DualModel {
  static constexpr int kStates = NpsAuv::kStates, kInputs = NpsAuv::kInputs;
  Variant variant;
  Current current;
  template <class TX, class TU>
  void evaluate(const TX* x, const TU* u, TU* xdot) const {
    evaluate_model(variant, current, x, u, xdot);
  }
  [[noreturn]] void non_finite(const double* x, const double* u, const std::string& quantity, double value) const {
    throw_non_finite(x, u, quantity, value);
  }
  std::string rate_name(int i) const { return qsscontrol::rate_name(i); }
  std::string variable_name(int k) const { return k < kStates ? kStateNames[k] : kInputNames[k - kStates]; }
  const char* name() const { return "NpsAuv"; }
};

NpsAuv::DualModel NpsAuv::dual_model() const { return DualModel{variant_, water(current_ned_)}; }

template class DualPlant<NpsAuv>;

DependencyPattern NpsAuv::dependency_pattern() const {
  constexpr int z = kStates;  // offset of the inputs in z = [x; u]
  DependencyPattern pattern = DependencyPattern::Constant(kStates, kStates + kInputs, false);
  // Which z_k enter each force for these parameter values (W = B and xG = yG = xB = yB = zB = 0
  // remove every restoring term except K's and M's via zG; Kdb2 = 0 removes the bow planes from
  // K; only the epsilon terms bring n into Z, K and M).
  const std::vector<int> force_inputs[6] = {
      {kU, kV, kW, kP, kQ, kR, z + kRudder, z + kSternPlanes, z + kBowPlanesTopBottom,
       z + kBowPlaneStarboard, z + kBowPlanePort, z + kShaftSpeed},                     // X
      {kU, kV, kW, kP, kQ, kR, z + kRudder},                                            // Y
      {kU, kV, kW, kP, kQ, kR, z + kSternPlanes, z + kBowPlaneStarboard, z + kBowPlanePort,
       z + kShaftSpeed},                                                                // Z
      {kU, kV, kW, kP, kQ, kR, kPhi, kTheta, z + kShaftSpeed},                          // K
      {kU, kV, kW, kP, kQ, kR, kTheta, z + kSternPlanes, z + kBowPlaneStarboard,
       z + kBowPlanePort, z + kShaftSpeed},                                             // M
      {kU, kV, kW, kP, kQ, kR, z + kRudder},                                            // N
  };
  // Minv has no zero entry, so every acceleration sees every force.
  for (int i = 0; i < 6; ++i)
    for (int f = 0; f < 6; ++f)
      if (kMinv[i][f] != 0.0)
        for (int k : force_inputs[f]) pattern(i, k) = true;
  // A current brings the attitude into every force (nu_c = R^T v_c) and the rates into every
  // linear acceleration (nu_c x omega).
  if (!water(current_ned_).none())
    for (int i = 0; i < 6; ++i)
      for (int k : {kP, kQ, kR, kPhi, kTheta, kPsi}) pattern(i, k) = true;

  const auto set = [&](int row, std::initializer_list<int> cols) {
    for (int k : cols) pattern(row, k) = true;
  };
  set(kX, {kU, kV, kW, kPhi, kTheta, kPsi});
  set(kY, {kU, kV, kW, kPhi, kTheta, kPsi});
  set(kZ, {kU, kV, kW, kPhi, kTheta});
  set(kPhi, {kP, kQ, kR, kPhi, kTheta});
  set(kTheta, {kQ, kR, kPhi});
  set(kPsi, {kQ, kR, kPhi, kTheta});
  return pattern;
}

NpsAuv::ForceVector NpsAuv::generalized_forces(const double* x, const double* u) const {
  const Attitude<double> a = attitude(x);
  double tau[6];
  body_forces(variant_, x, u, a, tau);
  ForceVector out;
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(tau[i]))
      throw_non_finite(x, u, std::string("force ") + "XYZKMN"[i], tau[i]);
    out[i] = tau[i];
  }
  return out;
}

NpsAuv::CrossFlowVector NpsAuv::crossflow_forces(const double* x) const {
  const CrossFlow<double> cf = crossflow(variant_, x[kV], x[kW], x[kQ], x[kR]);
  CrossFlowVector out;
  out << cf.Y, cf.Z, cf.M, cf.N;
  return out;
}

namespace {

// The tuned baseline gains of this vehicle, over the laws' own defaults (pid_gain_table(),
// smc_gain_table()): pole placement on the exact linearisation at 1.5 m/s straight and level.
std::map<std::string, std::map<std::string, double>> npsauv_baseline_gains() {
  return {
      // scripts/tuning/pid_design.py npsauv (pole placement at 1.5 m/s; docs/baselines.md)
      {"pid",
       {
           {"heading_kd", 1.8798763369738087},
           {"nomoto_gain", 0.3347573401392156},
           {"nomoto_time", 4.799793894956348},
           {"rudder_sign", -1.0},
           {"depth_kp", 0.0625},
           {"depth_gradient_gain", 0.24},
           {"pitch_kp", 4.994997973486357},
           {"pitch_kd", 4.0883214988092975},
           {"pitch_ki", 0.37851205929499765},
           {"stern_sign", -1.0},
       }},
      // scripts/tuning/smc_design.py npsauv (Healey-Lienard design at 1.5 m/s; docs/baselines.md)
      {"smc",
       {
           {"steering.k0", 0.9136294623064295},
           {"steering.k1", -1.2864942261787489},
           {"steering.k2", 0.0},
           {"steering.s0", 0.13585837278704277},
           {"steering.s1", 0.822244571598546},
           {"steering.s2", 0.5526810717044511},
           {"steering.s_dot_b", -0.07345894176993611},
           {"steering.eta", 0.03},
           {"steering.phi", 0.1},
           {"steering.error_limit0", 0.0},
           {"steering.error_limit1", 0.0},
           {"steering.error_limit2", 0.3},
           {"diving.k0", -1.8549659829843137},
           {"diving.k1", 0.4483586698281221},
           {"diving.k2", -0.488218278546355},
           {"diving.k3", 0.0},
           {"diving.s0", -0.16173086047611973},
           {"diving.s1", 0.8034267612953486},
           {"diving.s2", 0.5690202534942058},
           {"diving.s3", -0.0675612249556704},
           {"diving.s_dot_b", -0.09519533124186318},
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

PlantDescriptor NpsAuv::descriptor() const {
  PlantDescriptor d;
  d.model = "npsauv";
  const StateVector scales = state_scales();
  for (int i = 0; i < kStates; ++i) d.states.push_back({kStateNames[i], kStateUnits[i], scales[i], is_angle(i)});
  const InputVector lower = input_lower(), upper = input_upper();
  const InputVector clip_lower = saturation_lower(), clip_upper = saturation_upper();
  for (int i = 0; i < kInputs; ++i)
    d.inputs.push_back({kInputNames[i], kInputUnits[i], lower[i], upper[i], kRateLimits[i], kPenalties[i],
                        clip_lower[i], clip_upper[i]});
  // A speed reference needs a trim rpm within 0..1500: u <= 1500 pi / 2500 = 1.885 m/s; above
  // the model's domain threshold at the low end.
  const double top_speed = kShaftSpeedLimit * kPi / 2500.0;
  char speeds[96];
  std::snprintf(speeds, sizeof speeds, "a surge speed in (0, %.3f] m/s (1500 rpm sustains %.3f m/s)", top_speed,
                top_speed);
  d.reference_ranges.push_back({kU, kMinSurgeSpeed, top_speed, speeds});
  for (const auto& range : depth_and_pitch_ranges(kZ, kTheta)) d.reference_ranges.push_back(range);
  d.safe_envelope = safe_envelope();
  d.roles = PlantRoles{kU, kPsi, kX, kY, kZ, kShaftSpeed};  // surge, heading, north, east, depth; thrust
  d.trim = [](const Vector& x) {
    if (x.size() != kStates) throw std::invalid_argument("NpsAuv trim: the state needs 12 values");
    Vector u = Vector::Zero(kInputs);
    u[kShaftSpeed] = trim_rpm(x[kU]);
    return u;
  };
  d.baseline_gains = npsauv_baseline_gains();
  d.rigid_body = {{kU, kV, kW, kP, kQ, kR, kX, kY, kZ, kPhi, kTheta, kPsi}, inverse_mass_matrix()};
  return d;
}

}  // namespace qsscontrol

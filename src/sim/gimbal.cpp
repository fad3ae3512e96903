// The two-axis gimbal's kinematics and LOS metrics (docs/two-axis.md; the
// equation numbers are that page's).
#include "eostab/sim/gimbal.hpp"

#include <charconv>
#include <cmath>
#include <limits>

#include "eostab/sim/random.hpp"

namespace eostab::gimbal {

Vec3 yaw_frame_rate(const Vec3& w, double psi, double psi_dot) noexcept {
  // ω_yaw = R_z(ψ)ᵀ ω_b + (0, 0, ψ̇)   (eq. 3)
  const double c = std::cos(psi), s = std::sin(psi);
  return {c * w[0] + s * w[1], -s * w[0] + c * w[1], w[2] + psi_dot};
}

Vec3 pitch_frame_rate(const Vec3& w, double theta, double theta_dot) noexcept {
  // ω_pitch = R_y(θ)ᵀ ω_yaw + (0, θ̇, 0)   (eq. 4)
  const double c = std::cos(theta), s = std::sin(theta);
  return {c * w[0] - s * w[2], w[1] + theta_dot, s * w[0] + c * w[2]};
}

Vec3 los_in_base(double psi, double theta) noexcept {
  // ℓ_b = R_z(ψ) R_y(θ) e_x   (eq. 5)
  const double ct = std::cos(theta);
  return {std::cos(psi) * ct, std::sin(psi) * ct, -std::sin(theta)};
}

Vec3 rotate(const Quat& q, const Vec3& v) noexcept {
  // ℓ = R(q) v = v + 2 w (u × v) + 2 u × (u × v), u = (x, y, z)   (eq. 6)
  const Vec3 u{q[1], q[2], q[3]};
  const Vec3 t = cross(u, v);
  const Vec3 t2 = cross(u, t);
  return {v[0] + 2.0 * (q[0] * t[0] + t2[0]), v[1] + 2.0 * (q[0] * t[1] + t2[1]), v[2] + 2.0 * (q[0] * t[2] + t2[2])};
}

Quat attitude_rate(const Quat& q, const Vec3& w) noexcept {
  // q̇ = ½ q ⊗ (0, ω_b)   (eq. 7)
  return {0.5 * (-q[1] * w[0] - q[2] * w[1] - q[3] * w[2]), 0.5 * (q[0] * w[0] + q[2] * w[2] - q[3] * w[1]),
          0.5 * (q[0] * w[1] + q[3] * w[0] - q[1] * w[2]), 0.5 * (q[0] * w[2] + q[1] * w[1] - q[2] * w[0])};
}

Vec3 los_command(double az, double el) noexcept {
  // ℓ_c = (cos ε cos λ, cos ε sin λ, -sin ε)   (eq. 8)
  const double ce = std::cos(el);
  return {ce * std::cos(az), ce * std::sin(az), -std::sin(el)};
}

double angle_between(const Vec3& a, const Vec3& b) noexcept {
  // δ = atan2(|a × b|, a · b)   (eq. 9)
  const Vec3 c = cross(a, b);
  return std::atan2(std::sqrt(dot(c, c)), dot(a, b));
}

SkyError sky_error(const Vec3& los, double az, double el) noexcept {
  // e_az = ℓ · (-sin λ, cos λ, 0),  e_el = ℓ · (-sin ε cos λ, -sin ε sin λ, -cos ε)   (eq. 10)
  const double ca = std::cos(az), sa = std::sin(az), ce = std::cos(el), se = std::sin(el);
  return {-sa * los[0] + ca * los[1], -se * ca * los[0] - se * sa * los[1] - ce * los[2]};
}

KinematicRates kinematic_rates(const Vec3& w, double psi, double theta, double omega_yaw, double omega_pitch) noexcept {
  KinematicRates k;
  const double cp = std::cos(psi), sp = std::sin(psi);
  // The base rate under each axis   (eq. 11): (R_zᵀ ω_b)_z and (R_zᵀ ω_b)_y.
  k.yaw_base_rad_s = w[2];
  k.pitch_base_rad_s = -sp * w[0] + cp * w[1];
  k.psi_dot_rad_s = omega_yaw - k.yaw_base_rad_s;        // ω_yaw,z = r + ψ̇ = ω_y   (eq. 3)
  k.theta_dot_rad_s = omega_pitch - k.pitch_base_rad_s;  // ω_pitch,y = ω_yaw,y + θ̇ = ω_p   (eq. 4)
  const double yaw_x = cp * w[0] + sp * w[1];            // ω_yaw,x   (eq. 3)
  const double ct = std::cos(theta), st = std::sin(theta);
  k.gyro_y_rad_s = omega_pitch;
  k.gyro_z_rad_s = st * yaw_x + ct * omega_yaw;  // ω_pitch,z   (eq. 4)
  // σ = g_z / cos θ   (eq. 12), cos θ held at ±kMinSecantCos near the zenith
  const double c = std::fabs(ct) < kMinSecantCos ? (ct < 0.0 ? -kMinSecantCos : kMinSecantCos) : ct;
  k.secant_rad_s = k.gyro_z_rad_s / c;
  return k;
}

namespace {
// Each body axis has its own random stream (a random or psd profile on q
// draws the single-axis stream, as in a single-axis run).
constexpr std::uint64_t kGimbalStreamBodyP = 0x6761'6d62'0001ULL;
constexpr std::uint64_t kGimbalStreamBodyR = 0x6761'6d62'0003ULL;
}  // namespace

BodyRates::BodyRates(const BodyRateSpec& spec, double duration_s, std::uint64_t seed)
    : p_(spec.p, duration_s, derive_seed(seed, kGimbalStreamBodyP)),
      q_(spec.q, duration_s, derive_seed(seed, kStreamBaseMotion)),
      r_(spec.r, duration_s, derive_seed(seed, kGimbalStreamBodyR)) {}

std::string los_trace_to_csv(const LosTrace& tr, const std::string& comments) {
  std::string out = comments;
  out += kLosCsvHeader;
  out += '\n';
  const std::vector<double>* const cols[] = {&tr.t_s,           &tr.los_error_rad,     &tr.az_error_rad,
                                             &tr.el_error_rad,  &tr.los_azimuth_rad,   &tr.los_elevation_rad,
                                             &tr.psi_rad,       &tr.theta_rad};
  char buf[40];
  for (std::size_t i = 0; i < tr.size(); ++i) {
    for (std::size_t c = 0; c < 8; ++c) {
      if (c) out += ',';
      const auto res = std::to_chars(buf, buf + sizeof buf, (*cols[c])[i]);  // shortest round-trip text
      out.append(buf, res.ptr);
    }
    out += '\n';
  }
  return out;
}

LosMetrics los_metrics(const LosTrace& tr, double transient_s) noexcept {
  LosMetrics m;
  double sum2 = 0.0, max = 0.0, az = 0.0, el = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < tr.size(); ++i) {
    if (tr.t_s[i] < transient_s) continue;
    const double e = tr.los_error_rad[i];
    sum2 += e * e;
    max = std::fmax(max, std::fabs(e));
    az += tr.az_error_rad[i];
    el += tr.el_error_rad[i];
    ++n;
  }
  if (n == 0) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan, nan};
  }
  const double count = static_cast<double>(n);
  az /= count;
  el /= count;
  double jit2 = 0.0;
  for (std::size_t i = 0; i < tr.size(); ++i) {
    if (tr.t_s[i] < transient_s) continue;
    const double da = tr.az_error_rad[i] - az, de = tr.el_error_rad[i] - el;
    jit2 += da * da + de * de;  // |e_sky - mean|²
  }
  m.los_rms_error_rad = std::sqrt(sum2 / count);
  m.los_max_error_rad = max;
  m.los_jitter_rms_rad = std::sqrt(jit2 / count);
  return m;
}

}  // namespace eostab::gimbal

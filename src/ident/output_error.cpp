// The output-error fit of the identification, with Ceres Solver. All
// residuals of a log come from one simulation, so an EvaluationCallback
// simulates every log once per parameter point (with ceres::Jet forward
// sensitivities when Ceres asks for Jacobians) and one small residual block per
// sample and channel reads the cache:
//
//   r_k = (y_k - ŷ_k(p)) / σ,   ∂r_k/∂p = -(∂ŷ_k/∂p) / σ.
//
// σ (per channel) is estimated from the residuals, so the covariance of the
// scaled problem is the parameters' covariance (Ceres assumes unit variance).
#include <ceres/ceres.h>
#include <ceres/jet.h>
#include <glog/logging.h>

#include <Eigen/Dense>
#include <algorithm>
#include <deque>
#include <cmath>
#include <limits>

#include "eostab/sim/scenario.hpp"
#include "internal.hpp"

namespace eostab::ident::detail {

const char* param_name(int index) {
  switch (index) {
    case kA: return "a_per_s";
    case kB: return "b_rad_s2_per_V";
    case kC: return "coulomb_rad_s2";
    case kDs: return "static_rad_s2";
    case kVs: return "stribeck_velocity_rad_s";
    case kD0: return "offset_rad_s2";
    case kTau: return "delay_s";
    case kW0: return "the initial rate";
    case kTh0: return "the initial angle";
    default: return "?";
  }
}

namespace {

using Jet = ceres::Jet<double, kDims>;

/// Simulated outputs and their sensitivities, per log.
struct Cache {
  struct Log {
    std::vector<double> w, th;    ///< values at each sample
    std::vector<double> dw, dth;  ///< kDims derivatives per sample
    std::vector<Jet> jw, jth;     ///< work storage of the Jet simulation
    std::vector<double> sw, sth;  ///< work storage of the double simulation
  };
  std::vector<Log> logs;
  bool ok{false};
  bool have_jacobians{false};
};

/// The parameter storage Ceres works on: the globals and one (ω0, θ0) per log.
struct Storage {
  std::array<double, kGlobals> g{};
  std::vector<std::array<double, 2>> x0;
  [[nodiscard]] Params<double> params() const { return {g[kA], g[kB], g[kC], g[kDs], g[kVs], g[kD0], g[kTau]}; }
};

class Simulation final : public ceres::EvaluationCallback {
 public:
  Simulation(const std::vector<Prepared>& logs, const Shape& shape, const Storage& st, Cache& cache,
             const std::vector<std::size_t>& which)
      : logs_(logs), shape_(shape), st_(st), cache_(cache), which_(which) {}

  void PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) override {
    if (!new_evaluation_point && (!evaluate_jacobians || cache_.have_jacobians)) return;
    cache_.ok = true;
    cache_.have_jacobians = evaluate_jacobians;
    for (std::size_t l : which_) {
      if (!run(l, evaluate_jacobians)) {
        cache_.ok = false;
        return;
      }
    }
  }

 private:
  bool run(std::size_t l, bool jac) {
    const Prepared& L = logs_[l];
    Cache::Log& c = cache_.logs[l];
    const double* u = L.log->u_V.data();
    if (!jac) {
      const Params<double> p = st_.params();
      if (!simulate(p, shape_, L.period_s, L.substeps, u, L.n, L.first, st_.x0[l][0], st_.x0[l][1], c.sw.data(), c.sth.data())) return false;
      for (std::size_t k = L.first; k < L.n; ++k) {
        c.w[k] = c.sw[k];
        c.th[k] = c.sth[k];
      }
      return true;
    }
    const auto& g = st_.g;
    const Params<Jet> p{Jet(g[kA], kA), Jet(g[kB], kB), Jet(g[kC], kC),    Jet(g[kDs], kDs),
                        Jet(g[kVs], kVs), Jet(g[kD0], kD0), Jet(g[kTau], kTau)};
    if (!simulate(p, shape_, L.period_s, L.substeps, u, L.n, L.first, Jet(st_.x0[l][0], kW0), Jet(st_.x0[l][1], kTh0), c.jw.data(),
                  c.jth.data()))
      return false;
    for (std::size_t k = L.first; k < L.n; ++k) {
      c.w[k] = c.jw[k].a;
      c.th[k] = c.jth[k].a;
      for (int j = 0; j < kDims; ++j) {
        c.dw[k * kDims + static_cast<std::size_t>(j)] = c.jw[k].v[j];
        c.dth[k * kDims + static_cast<std::size_t>(j)] = c.jth[k].v[j];
      }
    }
    return true;
  }

  const std::vector<Prepared>& logs_;
  const Shape& shape_;
  const Storage& st_;
  Cache& cache_;
  const std::vector<std::size_t>& which_;
};

/// One sample of one channel: r = scale (y - ŷ). The blocks are the seven
/// globals and the log's ω0 and θ0 (constant blocks get no Jacobian).
class SampleResidual final : public ceres::SizedCostFunction<1, 1, 1, 1, 1, 1, 1, 1, 1, 1> {
 public:
  SampleResidual(const Cache* cache, std::size_t log, std::size_t k, bool angle, double y, const double* scale)
      : cache_(cache), log_(log), k_(k), angle_(angle), y_(y), scale_(scale) {}

  bool Evaluate(double const* const* /*parameters: read through the cache*/, double* residuals,
                double** jacobians) const override {
    if (!cache_->ok) return false;
    const Cache::Log& c = cache_->logs[log_];
    const double s = *scale_;
    residuals[0] = s * (y_ - (angle_ ? c.th[k_] : c.w[k_]));
    if (jacobians != nullptr) {
      if (!cache_->have_jacobians) return false;
      const double* d = (angle_ ? c.dth.data() : c.dw.data()) + k_ * kDims;
      for (int j = 0; j < kDims; ++j)
        if (jacobians[j] != nullptr) jacobians[j][0] = -s * d[j];
    }
    return true;
  }

 private:
  const Cache* cache_;
  std::size_t log_, k_;
  bool angle_;
  double y_;
  const double* scale_;
};

/// A problem over some logs: residual blocks for their samples in [from, to).
struct Fit {
  Storage st;
  Cache cache;
  std::deque<SampleResidual> blocks;  // cost functions cannot move: a deque keeps them in place
  double scale_rate{1.0}, scale_angle{1.0};
  std::vector<std::size_t> which;
  std::unique_ptr<Simulation> sim;
  std::unique_ptr<ceres::Problem> problem;
};

void allocate(Cache& cache, const std::vector<Prepared>& logs) {
  cache.logs.resize(logs.size());
  for (std::size_t l = 0; l < logs.size(); ++l) {
    const std::size_t n = logs[l].n;
    Cache::Log& c = cache.logs[l];
    c.w.assign(n, 0.0);
    c.th.assign(n, 0.0);
    c.dw.assign(n * kDims, 0.0);
    c.dth.assign(n * kDims, 0.0);
    c.jw.assign(n, Jet(0.0));
    c.jth.assign(n, Jet(0.0));
    c.sw.assign(n, 0.0);
    c.sth.assign(n, 0.0);
  }
}

/// Builds the problem; `globals_free` false holds every global constant (the
/// initial-state fit of a validation log).
void build(Fit& f, const std::vector<Prepared>& logs, const Shape& shape, const Free& free, bool globals_free,
           bool whole_log) {
  f.sim = std::make_unique<Simulation>(logs, shape, f.st, f.cache, f.which);
  ceres::Problem::Options po;
  po.evaluation_callback = f.sim.get();
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  f.problem = std::make_unique<ceres::Problem>(po);
  ceres::Problem& pr = *f.problem;
  double* g = f.st.g.data();
  for (std::size_t l : f.which) {
    const Prepared& L = logs[l];
    const std::size_t end = whole_log ? L.n : L.split;
    double* x = f.st.x0[l].data();
    for (std::size_t k = L.first; k < end; ++k) {
      for (int ch = 0; ch < 2; ++ch) {
        const bool angle = ch == 1;
        if (angle ? !free.angle : !free.rate) continue;
        const double y = angle ? L.log->theta_rad[k] : L.log->omega_rad_s[k];
        f.blocks.emplace_back(&f.cache, l, k, angle, y, angle ? &f.scale_angle : &f.scale_rate);
        pr.AddResidualBlock(&f.blocks.back(), nullptr, g + kA, g + kB, g + kC, g + kDs, g + kVs, g + kD0, g + kTau,
                            x, x + 1);
      }
    }
    // The initial rate is always estimated; the initial angle only when the angle is fitted.
    if (!free.angle) pr.SetParameterBlockConstant(x + 1);
  }
  for (int j = 0; j < kGlobals; ++j)
    if (!globals_free || !free.global[static_cast<std::size_t>(j)]) pr.SetParameterBlockConstant(g + j);
}

ceres::Solver::Options solver_options(const IdentOptions& o) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = o.max_iterations;
  so.num_threads = 1;
  so.function_tolerance = 1e-9;  // relative cost change: a step of 0.01 σ changes more (docs/identify.md)
  so.parameter_tolerance = 1e-10;
  so.gradient_tolerance = 1e-14;
  so.logging_type = std::getenv("EOSTAB_TRACE") ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  so.minimizer_progress_to_stdout = std::getenv("EOSTAB_TRACE") != nullptr;
  std::string why;
  if (!so.IsValid(&why)) throw std::logic_error("identify: invalid Ceres options: " + why);
  return so;
}

/// Residual sums of squares per channel at the current point (unscaled).
void channel_rss(const Fit& f, const std::vector<Prepared>& logs, const Free& free, bool whole_log, double& rss_w,
                 std::size_t& n_w, double& rss_th, std::size_t& n_th) {
  rss_w = rss_th = 0.0;
  n_w = n_th = 0;
  for (std::size_t l : f.which) {
    const Prepared& L = logs[l];
    const Cache::Log& c = f.cache.logs[l];
    const std::size_t end = whole_log ? L.n : L.split;
    for (std::size_t k = L.first; k < end; ++k) {
      if (free.rate) {
        const double e = L.log->omega_rad_s[k] - c.w[k];
        rss_w += e * e;
        ++n_w;
      }
      if (free.angle) {
        const double e = L.log->theta_rad[k] - c.th[k];
        rss_th += e * e;
        ++n_th;
      }
    }
  }
}

/// A first noise level for a channel: the RMS of the second difference over
/// √6 (exact for white noise on a signal that is locally linear).
double noise_guess(const std::vector<Prepared>& logs, bool angle) {
  double sq = 0.0;
  std::size_t n = 0;
  for (const Prepared& L : logs) {
    if (!L.estimation) continue;
    const std::vector<double>& y = angle ? L.log->theta_rad : L.log->omega_rad_s;
    if (y.empty()) continue;
    for (std::size_t k = L.first + 1; k + 1 < L.split; ++k) {
      const double d2 = y[k + 1] - 2.0 * y[k] + y[k - 1];
      sq += d2 * d2;
      ++n;
    }
  }
  const double s = n > 0 ? std::sqrt(sq / static_cast<double>(n) / 6.0) : 0.0;
  return s > 0.0 ? s : 1e-6;
}

}  // namespace

void quiet_solver_logging() {
  // Ceres reports through glog what identify() reports itself (a failed
  // covariance, a rejected step); keep glog to fatal errors, once per process.
  static const bool once = [] {
    FLAGS_minloglevel = google::GLOG_FATAL;
    return true;
  }();
  (void)once;
}

OutputError output_error(const std::vector<Prepared>& logs, const Shape& shape, const Free& free,
                         const EquationError& start, const IdentOptions& options) {
  quiet_solver_logging();
  const std::string source = [&] {
    for (const Prepared& L : logs)
      if (L.estimation) return L.log->source;
    return std::string("<log>");
  }();
  Fit f;
  for (std::size_t l = 0; l < logs.size(); ++l)
    if (logs[l].estimation) f.which.push_back(l);
  const Params<double>& p0 = start.p;
  f.st.g = {p0.a, p0.b, p0.c, p0.ds, p0.vs, p0.d0, p0.tau};
  f.st.x0 = start.x0;
  allocate(f.cache, logs);
  build(f, logs, shape, free, true, false);
  ceres::Problem& pr = *f.problem;
  double* g = f.st.g.data();
  // Bounds where physics demands them: b keeps the sign of the start (the
  // command's polarity is not a fit parameter), friction levels are not
  // negative, the Stribeck velocity stays above the smoothing rate, the delay
  // lies in [0, delay_max].
  if (free.global[kB]) {
    if (g[kB] > 0.0) pr.SetParameterLowerBound(g + kB, 0, 0.0);
    else pr.SetParameterUpperBound(g + kB, 0, 0.0);
  }
  if (free.global[kC]) pr.SetParameterLowerBound(g + kC, 0, 0.0);
  if (free.global[kDs]) pr.SetParameterLowerBound(g + kDs, 0, 0.0);
  if (free.global[kVs]) pr.SetParameterLowerBound(g + kVs, 0, shape.phi);
  if (free.global[kTau]) {
    pr.SetParameterLowerBound(g + kTau, 0, 0.0);
    pr.SetParameterUpperBound(g + kTau, 0, options.delay_max_s);
  }
  f.scale_rate = 1.0 / noise_guess(logs, false);
  f.scale_angle = free.angle ? 1.0 / noise_guess(logs, true) : 1.0;

  OutputError out;
  const ceres::Solver::Options so = solver_options(options);
  double sigma_w = 1.0 / f.scale_rate, sigma_th = 1.0 / f.scale_angle;
  std::size_t n_params = 0;
  for (int j = 0; j < kGlobals; ++j) n_params += free.global[static_cast<std::size_t>(j)] ? 1 : 0;
  n_params += f.which.size() * (free.angle ? 2 : 1);
  // With two channels the weights depend on σ, which depends on the fit:
  // iterate (a few passes settle it); with one channel one pass is enough.
  const int passes = free.rate && free.angle ? 4 : 1;
  for (int pass = 0; pass < passes; ++pass) {
    ceres::Solver::Summary summary;
    ceres::Solve(so, &pr, &summary);
    if (!summary.IsSolutionUsable())
      throw ScenarioError(source, 0, 0, "",
                          "the output-error fit found no usable solution (" + summary.message +
                              "); check the columns and units, or try --friction none / a shorter --delay-max");
    if (pass == 0) out.initial_cost = summary.initial_cost;
    out.iterations += static_cast<int>(summary.iterations.size());
    out.termination = summary.BriefReport();
    out.final_cost = summary.final_cost;
    // σ² = RSS / (N - p), the degrees of freedom split in proportion to each channel's samples.
    f.sim->PrepareForEvaluation(false, true);
    double rss_w = 0, rss_th = 0;
    std::size_t n_w = 0, n_th = 0;
    channel_rss(f, logs, free, false, rss_w, n_w, rss_th, n_th);
    const double n_all = static_cast<double>(n_w + n_th);
    const double dof = std::max(1.0, n_all - static_cast<double>(n_params));
    const double sw = n_w > 0 ? std::sqrt(rss_w / (static_cast<double>(n_w) * dof / n_all)) : 1.0;
    const double sth = n_th > 0 ? std::sqrt(rss_th / (static_cast<double>(n_th) * dof / n_all)) : 1.0;
    const bool settled = std::fabs(sw / sigma_w - 1.0) < 0.02 && std::fabs(sth / sigma_th - 1.0) < 0.02;
    sigma_w = sw > 0.0 ? sw : 1e-12;
    sigma_th = sth > 0.0 ? sth : 1e-12;
    f.scale_rate = 1.0 / sigma_w;
    f.scale_angle = 1.0 / sigma_th;
    if (settled && pass > 0) break;
  }
  out.sigma_rate = free.rate ? sigma_w : std::numeric_limits<double>::quiet_NaN();
  out.sigma_angle = free.angle ? sigma_th : std::numeric_limits<double>::quiet_NaN();
  out.residuals = f.blocks.size();
  out.p = f.st.params();
  out.x0 = f.st.x0;

  // The estimated blocks, in a fixed order: globals, then each log's (ω0[, θ0]).
  std::vector<double*> blocks;
  for (int j = 0; j < kGlobals; ++j)
    if (free.global[static_cast<std::size_t>(j)]) {
      blocks.push_back(g + j);
      out.order.push_back(j);
    }
  for (std::size_t l : f.which) {
    blocks.push_back(f.st.x0[l].data());
    out.order.push_back(kDims * static_cast<int>(1 + l) + kW0);
    if (free.angle) {
      blocks.push_back(f.st.x0[l].data() + 1);
      out.order.push_back(kDims * static_cast<int>(1 + l) + kTh0);
    }
  }
  const std::vector<const double*> cblocks(blocks.begin(), blocks.end());
  const std::size_t np = blocks.size();

  // Identifiability: the condition number of the Jacobian with unit-norm
  // columns (units removed, only collinearity left), and what its smallest
  // singular direction mixes.
  f.sim->PrepareForEvaluation(true, true);
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  ceres::CRSMatrix crs;
  if (!pr.Evaluate(eo, nullptr, nullptr, nullptr, &crs))
    throw ScenarioError(source, 0, 0, "", "the model diverges at the fitted parameters");
  Eigen::MatrixXd jtj = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(np), static_cast<Eigen::Index>(np));
  {
    Eigen::VectorXd rowv(static_cast<Eigen::Index>(np));
    for (int r = 0; r < crs.num_rows; ++r) {
      rowv.setZero();
      for (int q = crs.rows[static_cast<std::size_t>(r)]; q < crs.rows[static_cast<std::size_t>(r) + 1]; ++q)
        rowv(crs.cols[static_cast<std::size_t>(q)]) = crs.values[static_cast<std::size_t>(q)];
      jtj.selfadjointView<Eigen::Lower>().rankUpdate(rowv);
    }
    jtj = jtj.selfadjointView<Eigen::Lower>();
  }
  Eigen::VectorXd d = jtj.diagonal();
  for (Eigen::Index i = 0; i < d.size(); ++i) d(i) = d(i) > 0.0 ? 1.0 / std::sqrt(d(i)) : 0.0;
  const Eigen::MatrixXd corr_info = d.asDiagonal() * jtj * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(corr_info);
  const double lmin = eig.eigenvalues()(0), lmax = eig.eigenvalues()(static_cast<Eigen::Index>(np) - 1);
  out.condition_number = lmin > 0.0 ? std::sqrt(lmax / lmin) : std::numeric_limits<double>::infinity();
  const auto unidentifiable = [&](const std::string& why) {
    std::string which;
    const Eigen::VectorXd v = eig.eigenvectors().col(0);
    for (std::size_t i = 0; i < np; ++i)
      if (std::fabs(v(static_cast<Eigen::Index>(i))) > 0.2 || d(static_cast<Eigen::Index>(i)) == 0.0)
        which += (which.empty() ? "" : ", ") + std::string(param_name(out.order[i] % kDims));
    throw ScenarioError(source, 0, 0, "",
                        "the log cannot identify the model: " + which + " cannot be told apart (" + why +
                            "); excite the axis with a varying command above the friction breakaway (eostab "
                            "excite), or estimate fewer terms");
  };
  for (Eigen::Index i = 0; i < d.size(); ++i)
    if (d(i) == 0.0) unidentifiable("the output does not depend on " + std::string(param_name(out.order[static_cast<std::size_t>(i)] % kDims)));
  if (!(out.condition_number < 1e7)) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "condition number %.3g of the scaled Jacobian", out.condition_number);
    unidentifiable(buf);
  }

  // The covariance at the solution: residuals scaled by 1/σ, dense SVD (small
  // problem; SVD also detects rank deficiency, and a failed Compute must not
  // reach GetCovarianceMatrix).
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.num_threads = 1;
  // Ceres tests the raw Jacobian, whose columns carry the parameters' units
  // (1/s, s, rad/s² ...): its default limit would refuse a well-posed problem
  // with small-unit parameters. The identifiability test is the scaled
  // condition number above; here only true rank deficiency fails.
  co.min_reciprocal_condition_number = 1e-24;
  ceres::Covariance cov(co);
  if (!cov.Compute(cblocks, &pr)) unidentifiable("the covariance is rank-deficient");
  std::vector<double> flat(np * np, 0.0);
  if (!cov.GetCovarianceMatrix(cblocks, flat.data())) unidentifiable("the covariance could not be read");
  out.covariance.assign(np, std::vector<double>(np, 0.0));
  for (std::size_t i = 0; i < np; ++i)
    for (std::size_t j = 0; j < np; ++j) out.covariance[i][j] = flat[i * np + j];
  return out;
}

std::array<double, 2> fit_initial_state(const Prepared& log, const Shape& shape, const Free& free,
                                        const Params<double>& p, std::array<double, 2> start, double sigma_rate,
                                        double sigma_angle) {
  std::vector<Prepared> one{log};
  one[0].estimation = true;
  Fit f;
  f.which = {0};
  f.st.g = {p.a, p.b, p.c, p.ds, p.vs, p.d0, p.tau};
  f.st.x0 = {start};
  f.scale_rate = std::isfinite(sigma_rate) && sigma_rate > 0.0 ? 1.0 / sigma_rate : 1.0;
  f.scale_angle = std::isfinite(sigma_angle) && sigma_angle > 0.0 ? 1.0 / sigma_angle : 1.0;
  allocate(f.cache, one);
  Free fr = free;
  fr.rate = free.rate && log.has_rate;
  fr.angle = free.angle && log.has_angle;
  build(f, one, shape, fr, false, true);
  IdentOptions o;
  o.max_iterations = 50;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options(o), f.problem.get(), &summary);
  if (!summary.IsSolutionUsable())
    throw ScenarioError(log.log->source, 0, 0, "",
                        "the identified model diverges on this validation log (" + summary.message + ")");
  return f.st.x0[0];
}

}  // namespace eostab::ident::detail

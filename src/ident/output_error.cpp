// The output-error fit of the identification, with Ceres Solver. All
// residuals of a log come from one simulation, so an EvaluationCallback
// simulates every log once per parameter point (with ceres::Jet forward
// sensitivities when Ceres asks for Jacobians: one derivative per estimated
// parameter, the Jet sized to their number) and one residual block per chunk
// of samples reads the cache:
//
//   r_k = (y_k - ŷ_k(p)) / σ,   ∂r_k/∂p = -(∂ŷ_k/∂p) / σ.
//
// σ (per channel) is estimated from the residuals, so the covariance of the
// scaled problem is the parameters' covariance (Ceres assumes unit variance).
// The covariance comes from the QR factor R of the unit-column Jacobian:
// C = D (RᵀR)⁻¹ D (white residuals), and Newey-West's sandwich
// C S C (residuals correlated in time, eostab/ident/identify.hpp; S in
// hac.cpp). One problem, its solves and its covariance share the cache and the
// block layout, so they stay in one file (about 650 lines).
#include <ceres/ceres.h>
#include <ceres/jet.h>
#include <glog/logging.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include "eostab/analysis/run.hpp"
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

/// Samples per residual block: few blocks (Ceres' per-block cost is paid per
/// chunk, not per sample), each still small.
constexpr std::size_t kChunk = 512;

/// Which of the kDims parameters carry a derivative in the Jets, and where.
struct Slots {
  std::array<int, kDims> of{};
  int n{0};
};

Slots slots_for(const Free& free, bool tau_free) {
  Slots s;
  s.of.fill(-1);
  for (int j = 0; j < kGlobals; ++j)
    if (free.global[static_cast<std::size_t>(j)] && (j != kTau || tau_free)) s.of[static_cast<std::size_t>(j)] = s.n++;
  s.of[kW0] = s.n++;
  if (free.angle) s.of[kTh0] = s.n++;
  return s;
}

/// Simulated outputs and their sensitivities, per log.
struct LogCache {
  std::vector<double> w, th;    ///< values at each sample
  std::vector<double> dw, dth;  ///< `stride` derivatives per sample (dth only when the angle is fitted)
};
struct Cache {
  std::vector<LogCache> logs;
  int stride{0};
  bool ok{false};
  bool have_jacobians{false};
};

/// The parameter storage Ceres works on: the globals and one (ω0, θ0) per log.
struct Storage {
  std::array<double, kGlobals> g{};
  std::vector<std::array<double, 2>> x0;
  [[nodiscard]] Params<double> params() const { return {g[kA], g[kB], g[kC], g[kDs], g[kVs], g[kD0], g[kTau]}; }
};

template <int N>
bool run_jets(const Prepared& L, std::size_t end, const Shape& shape, const Storage& st, std::size_t l,
              const Slots& sl, bool angle, LogCache& c) {
  using J = ceres::Jet<double, N>;
  const auto jet = [&](double v, int dim) {
    const int s = sl.of[static_cast<std::size_t>(dim)];
    return s >= 0 ? J(v, s) : J(v);
  };
  const auto& g = st.g;
  const Params<J> p{jet(g[kA], kA),   jet(g[kB], kB),   jet(g[kC], kC),    jet(g[kDs], kDs),
                    jet(g[kVs], kVs), jet(g[kD0], kD0), jet(g[kTau], kTau)};
  c.dw.resize(L.n * N);
  if (angle) c.dth.resize(L.n * N);
  return simulate_to(
      p, shape, L.period_s, L.substeps, L.log->u_V.data(), end, L.first, jet(st.x0[l][0], kW0), jet(st.x0[l][1], kTh0),
      [&](std::size_t k, const J& w, const J& th) {
        c.w[k] = w.a;
        c.th[k] = th.a;
        double* dw = c.dw.data() + k * N;
        for (int i = 0; i < N; ++i) dw[i] = w.v[i];
        if (angle) {
          double* dth = c.dth.data() + k * N;
          for (int i = 0; i < N; ++i) dth[i] = th.v[i];
        }
      },
      0.0, L.u_limit);
}

bool run_jets_n(int n, const Prepared& L, std::size_t end, const Shape& shape, const Storage& st, std::size_t l,
                const Slots& sl, bool angle, LogCache& c) {
  switch (n) {
    case 1: return run_jets<1>(L, end, shape, st, l, sl, angle, c);
    case 2: return run_jets<2>(L, end, shape, st, l, sl, angle, c);
    case 3: return run_jets<3>(L, end, shape, st, l, sl, angle, c);
    case 4: return run_jets<4>(L, end, shape, st, l, sl, angle, c);
    case 5: return run_jets<5>(L, end, shape, st, l, sl, angle, c);
    case 6: return run_jets<6>(L, end, shape, st, l, sl, angle, c);
    case 7: return run_jets<7>(L, end, shape, st, l, sl, angle, c);
    case 8: return run_jets<8>(L, end, shape, st, l, sl, angle, c);
    case 9: return run_jets<9>(L, end, shape, st, l, sl, angle, c);
    default: throw std::logic_error("identify: bad Jet size");
  }
}

class Simulation final : public ceres::EvaluationCallback {
 public:
  Simulation(const std::vector<Prepared>& logs, const Shape& shape, const Storage& st, Cache& cache,
             const std::vector<std::size_t>& which, const std::vector<std::size_t>& ends, const Slots& slots,
             bool angle)
      : logs_(logs), shape_(shape), st_(st), cache_(cache), which_(which), ends_(ends), slots_(slots), angle_(angle) {}

  void PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) override {
    if (!new_evaluation_point && (!evaluate_jacobians || cache_.have_jacobians)) return;
    cache_.ok = true;
    cache_.have_jacobians = evaluate_jacobians;
    cache_.stride = slots_.n;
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
    LogCache& c = cache_.logs[l];
    if (jac) return run_jets_n(slots_.n, L, ends_[l], shape_, st_, l, slots_, angle_, c);
    const Params<double> p = st_.params();
    return simulate_to(
        p, shape_, L.period_s, L.substeps, L.log->u_V.data(), ends_[l], L.first, st_.x0[l][0], st_.x0[l][1],
        [&](std::size_t k, double w, double th) {
          c.w[k] = w;
          c.th[k] = th;
        },
        0.0, L.u_limit);
  }

  const std::vector<Prepared>& logs_;
  const Shape& shape_;
  const Storage& st_;
  Cache& cache_;
  const std::vector<std::size_t>& which_;
  const std::vector<std::size_t>& ends_;
  const Slots& slots_;
  bool angle_;
};

/// The samples [k0, k1) of one log, each channel fitted: r = scale (y - ŷ),
/// 0 for a masked sample. The parameter blocks are the seven globals and the
/// log's ω0 and θ0 (constant blocks get no Jacobian).
class ChunkResidual final : public ceres::CostFunction {
 public:
  ChunkResidual(const Cache* cache, const Prepared* log, std::size_t index, std::size_t k0, std::size_t k1, bool rate,
                bool angle, const double* scale_rate, const double* scale_angle, const Slots* slots)
      : cache_(cache),
        log_(log),
        index_(index),
        k0_(k0),
        k1_(k1),
        rate_(rate),
        angle_(angle),
        scale_rate_(scale_rate),
        scale_angle_(scale_angle),
        slots_(slots) {
    set_num_residuals(static_cast<int>((k1 - k0) * ((rate ? 1 : 0) + (angle ? 1 : 0))));
    for (int j = 0; j < kDims; ++j) mutable_parameter_block_sizes()->push_back(1);
  }

  bool Evaluate(double const* const* /*parameters: read through the cache*/, double* residuals,
                double** jacobians) const override {
    if (!cache_->ok) return false;
    if (jacobians != nullptr && !cache_->have_jacobians) return false;
    const LogCache& c = cache_->logs[index_];
    const std::size_t stride = static_cast<std::size_t>(cache_->stride);
    const Slots& sl = *slots_;
    std::size_t row = 0;
    for (std::size_t k = k0_; k < k1_; ++k) {
      const bool masked = log_->masked(k);
      for (int ch = 0; ch < 2; ++ch) {
        const bool angle = ch == 1;
        if (angle ? !angle_ : !rate_) continue;
        const double s = angle ? *scale_angle_ : *scale_rate_;
        const double y = angle ? log_->log->theta_rad[k] : log_->log->omega_rad_s[k];
        const double yh = angle ? c.th[k] : c.w[k];
        residuals[row] = masked ? 0.0 : s * (y - yh);
        if (jacobians != nullptr) {
          const double* d = (angle ? c.dth.data() : c.dw.data()) + k * stride;
          for (int j = 0; j < kDims; ++j) {
            if (jacobians[j] == nullptr) continue;
            const int slot = sl.of[static_cast<std::size_t>(j)];
            jacobians[j][row] = masked || slot < 0 ? 0.0 : -s * d[slot];
          }
        }
        ++row;
      }
    }
    return true;
  }

 private:
  const Cache* cache_;
  const Prepared* log_;
  std::size_t index_, k0_, k1_;
  bool rate_, angle_;
  const double* scale_rate_;
  const double* scale_angle_;
  const Slots* slots_;
};

ceres::Solver::Options solver_options(int max_iterations, bool coarse = false) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = max_iterations;
  so.num_threads = 1;
  // Relative cost change: a step of 0.01 σ changes more (docs/identify.md). A
  // coarse solve (a delay profile's point, which only ranks delays) stops at 1e-6.
  so.function_tolerance = coarse ? 1e-6 : 1e-9;
  so.parameter_tolerance = coarse ? 1e-8 : 1e-10;
  so.gradient_tolerance = 1e-14;
  so.logging_type = std::getenv("EOSTAB_TRACE") ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  so.minimizer_progress_to_stdout = std::getenv("EOSTAB_TRACE") != nullptr;
  std::string why;
  if (!so.IsValid(&why)) throw std::logic_error("identify: invalid Ceres options: " + why);
  return so;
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
      if (L.masked(k - 1) || L.masked(k) || L.masked(k + 1)) continue;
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
  // Ceres reports through glog what identify() reports itself (a rejected
  // step); keep glog to fatal errors, once per process.
  static const bool once = [] {
    FLAGS_minloglevel = google::GLOG_FATAL;
    return true;
  }();
  (void)once;
}

struct OutputErrorFit::Impl {
  const std::vector<Prepared>& logs;
  const Shape& shape;
  Free free;
  IdentOptions options;
  std::string source;
  Storage st;
  Cache cache;
  Slots slots;
  std::vector<std::size_t> which;
  std::vector<std::size_t> ends;  ///< per log: one past the last sample a residual reads
  struct Block {
    std::size_t log, k0, k1;
  };
  std::vector<Block> block_info;
  std::deque<ChunkResidual> blocks;  // cost functions cannot move: a deque keeps them in place
  double scale_rate{1.0}, scale_angle{1.0};
  std::unique_ptr<Simulation> sim;
  std::unique_ptr<ceres::Problem> problem;
  int last_max_iterations{200};
  std::optional<double> last_tau_fixed;
  double last_tau_lo{0}, last_tau_hi{0};
  int total_iterations{0};
  double first_initial_cost{-1};
  std::string termination;
  bool globals_estimated{true};

  /// `globals_free` false: every global constant (the initial-state fit of a
  /// validation log over its whole length).
  Impl(const std::vector<Prepared>& prepared, const Shape& s, const Free& f, const IdentOptions& o, bool globals_free,
       bool whole_log)
      : logs(prepared), shape(s), free(f), options(o) {
    for (std::size_t i = 0; i < logs.size(); ++i)
      if (logs[i].estimation) which.push_back(i);
    source = which.empty() ? std::string("<log>") : logs[which.front()].log->source;
    st.x0.assign(logs.size(), {0.0, 0.0});
    cache.logs.resize(logs.size());
    for (std::size_t i : which) {
      cache.logs[i].w.assign(logs[i].n, 0.0);
      cache.logs[i].th.assign(logs[i].n, 0.0);
    }
    slots = slots_for(free, globals_free && free.global[kTau]);
    if (!globals_free) {
      slots.of.fill(-1);
      slots.n = 0;
      slots.of[kW0] = slots.n++;
      if (free.angle) slots.of[kTh0] = slots.n++;
    }
    ends.assign(logs.size(), 0);
    for (std::size_t i : which) ends[i] = std::max<std::size_t>(whole_log ? logs[i].n : logs[i].split, logs[i].first + 1);
    sim = std::make_unique<Simulation>(logs, shape, st, cache, which, ends, slots, free.angle);
    ceres::Problem::Options po;
    po.evaluation_callback = sim.get();
    po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem = std::make_unique<ceres::Problem>(po);
    ceres::Problem& pr = *problem;
    double* g = st.g.data();
    for (std::size_t l : which) {
      const Prepared& L = logs[l];
      const std::size_t end = whole_log ? L.n : L.split;
      double* x = st.x0[l].data();
      for (std::size_t k0 = L.first; k0 < end; k0 += kChunk) {
        const std::size_t k1 = std::min(end, k0 + kChunk);
        blocks.emplace_back(&cache, &L, l, k0, k1, free.rate, free.angle, &scale_rate, &scale_angle, &slots);
        block_info.push_back({l, k0, k1});
        pr.AddResidualBlock(&blocks.back(), nullptr, g + kA, g + kB, g + kC, g + kDs, g + kVs, g + kD0, g + kTau, x,
                            x + 1);
      }
      // The initial rate is always estimated; the initial angle only when the angle is fitted.
      if (!free.angle) pr.SetParameterBlockConstant(x + 1);
    }
    for (int j = 0; j < kGlobals; ++j)
      if (!globals_free || !free.global[static_cast<std::size_t>(j)]) pr.SetParameterBlockConstant(g + j);
    globals_estimated = globals_free;
  }

  /// Bounds where physics demands them: b keeps the sign of the start (the
  /// command's polarity is not a fit parameter), friction levels are not
  /// negative, the Stribeck velocity stays above the smoothing rate; the
  /// delay's bounds are set per solve.
  void set_bounds() {
    ceres::Problem& pr = *problem;
    double* g = st.g.data();
    if (free.global[kB]) {
      if (g[kB] > 0.0) pr.SetParameterLowerBound(g + kB, 0, 0.0);
      else pr.SetParameterUpperBound(g + kB, 0, 0.0);
    }
    if (free.global[kC]) pr.SetParameterLowerBound(g + kC, 0, 0.0);
    if (free.global[kDs]) pr.SetParameterLowerBound(g + kDs, 0, 0.0);
    if (free.global[kVs]) pr.SetParameterLowerBound(g + kVs, 0, shape.phi);
  }

  OutputErrorFit::Solve solve(int max_iterations, std::optional<double> tau_fixed, double lo, double hi,
                              bool coarse = false) {
    // The stop hook (IdentOptions::cancel): before each solver run, never within one.
    if (options.cancel != nullptr && options.cancel->load()) throw RunCancelled("the identification was cancelled");
    ceres::Problem& pr = *problem;
    double* g = st.g.data();
    last_max_iterations = max_iterations;
    last_tau_fixed = tau_fixed;
    last_tau_lo = lo;
    last_tau_hi = hi;
    if (globals_estimated && free.global[kTau]) {
      if (tau_fixed) {
        g[kTau] = *tau_fixed;
        pr.SetParameterBlockConstant(g + kTau);
      } else {
        g[kTau] = std::clamp(g[kTau], lo, hi);
        pr.SetParameterBlockVariable(g + kTau);
        pr.SetParameterLowerBound(g + kTau, 0, lo);
        pr.SetParameterUpperBound(g + kTau, 0, hi);
      }
      slots = slots_for(free, !tau_fixed);
    }
    cache.have_jacobians = false;
    cache.ok = false;
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options(max_iterations, coarse), &pr, &summary);
    // The callback's cache holds the last trial point, not necessarily the solution.
    sim->PrepareForEvaluation(false, true);
    OutputErrorFit::Solve out;
    out.initial_cost = summary.initial_cost;
    out.cost = summary.final_cost;
    out.iterations = static_cast<int>(summary.iterations.size());
    out.usable = summary.IsSolutionUsable();
    out.message = summary.message;
    total_iterations += out.iterations;
    if (first_initial_cost < 0.0) first_initial_cost = summary.initial_cost;
    termination = summary.BriefReport();
    return out;
  }

  /// Residual sums of squares per channel at the current point (unscaled, unmasked samples).
  void channel_rss(double& rss_w, std::size_t& n_w, double& rss_th, std::size_t& n_th) const {
    rss_w = rss_th = 0.0;
    n_w = n_th = 0;
    for (const Block& b : block_info) {
      const Prepared& L = logs[b.log];
      const LogCache& c = cache.logs[b.log];
      for (std::size_t k = b.k0; k < b.k1; ++k) {
        if (L.masked(k)) continue;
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

  [[nodiscard]] std::size_t unmasked_residuals() const {
    double a = 0, b = 0;
    std::size_t nw = 0, nth = 0;
    channel_rss(a, nw, b, nth);
    return nw + nth;
  }
};

OutputErrorFit::OutputErrorFit(const std::vector<Prepared>& logs, const Shape& shape, const Free& free,
                               const EquationError& start, const IdentOptions& options)
    : impl_(std::make_unique<Impl>(logs, shape, free, options, true, false)) {
  quiet_solver_logging();
  Impl& f = *impl_;
  const Params<double>& p0 = start.p;
  f.st.g = {p0.a, p0.b, p0.c, p0.ds, p0.vs, p0.d0, p0.tau};
  f.st.x0 = start.x0;
  f.set_bounds();
  f.scale_rate = 1.0 / noise_guess(logs, false);
  f.scale_angle = free.angle ? 1.0 / noise_guess(logs, true) : 1.0;
}

OutputErrorFit::~OutputErrorFit() = default;

OutputErrorFit::Solve OutputErrorFit::solve(int max_iterations, std::optional<double> tau_fixed, double tau_lo,
                                            double tau_hi, bool coarse) {
  return impl_->solve(max_iterations, tau_fixed, tau_lo, tau_hi, coarse);
}

FitPoint OutputErrorFit::point() const { return {impl_->st.params(), impl_->st.x0}; }

void OutputErrorFit::set_point(const FitPoint& p) {
  impl_->st.g = {p.p.a, p.p.b, p.p.c, p.p.ds, p.p.vs, p.p.d0, p.p.tau};
  impl_->st.x0 = p.x0;
  impl_->cache.ok = false;
  impl_->cache.have_jacobians = false;
}

std::size_t OutputErrorFit::residuals() const { return impl_->unmasked_residuals(); }

OutputError OutputErrorFit::finish() {
  Impl& f = *impl_;
  const std::vector<Prepared>& logs = f.logs;
  const Free& free = f.free;
  ceres::Problem& pr = *f.problem;
  double* g = f.st.g.data();
  OutputError out;
  std::size_t n_params = 0;
  for (int j = 0; j < kGlobals; ++j) n_params += free.global[static_cast<std::size_t>(j)] ? 1 : 0;
  n_params += f.which.size() * (free.angle ? 2 : 1);
  // σ² = RSS / (N - p), the degrees of freedom split in proportion to each
  // channel's samples. With two channels the weights depend on σ, which
  // depends on the fit: iterate (a few passes settle it).
  double sigma_w = 1.0 / f.scale_rate, sigma_th = 1.0 / f.scale_angle;
  const int passes = free.rate && free.angle ? 4 : 1;
  for (int pass = 0; pass < passes; ++pass) {
    if (pass > 0) {
      const OutputErrorFit::Solve s = f.solve(f.last_max_iterations, f.last_tau_fixed, f.last_tau_lo, f.last_tau_hi);
      if (!s.usable)
        throw ScenarioError(f.source, 0, 0, "",
                            "the output-error fit found no usable solution (" + s.message +
                                "); check the columns and units, or try --friction none / a shorter --delay-max");
    }
    double rss_w = 0, rss_th = 0;
    std::size_t n_w = 0, n_th = 0;
    f.channel_rss(rss_w, n_w, rss_th, n_th);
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
  out.residuals = f.unmasked_residuals();
  out.p = f.st.params();
  out.x0 = f.st.x0;
  out.iterations = f.total_iterations;
  out.termination = f.termination;
  out.initial_cost = f.first_initial_cost;

  // The estimated blocks, in a fixed order: globals, then each log's (ω0[, θ0]).
  const bool tau_estimated = free.global[kTau] && !f.last_tau_fixed.has_value();
  std::vector<double*> blocks;
  for (int j = 0; j < kGlobals; ++j)
    if (free.global[static_cast<std::size_t>(j)] && (j != kTau || tau_estimated)) {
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
  const std::size_t np = blocks.size();

  // The Jacobian and residuals at the solution, scaled by 1/σ.
  f.cache.ok = false;
  f.sim->PrepareForEvaluation(true, true);
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  ceres::CRSMatrix crs;
  double cost = 0.0;
  std::vector<double> residuals;
  if (!pr.Evaluate(eo, &cost, &residuals, nullptr, &crs))
    throw ScenarioError(f.source, 0, 0, "", "the model diverges at the fitted parameters");
  out.final_cost = cost;
  const Eigen::Index rows = crs.num_rows, cols = static_cast<Eigen::Index>(np);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(rows, cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int q = crs.rows[static_cast<std::size_t>(r)]; q < crs.rows[static_cast<std::size_t>(r) + 1]; ++q)
      J(r, crs.cols[static_cast<std::size_t>(q)]) = crs.values[static_cast<std::size_t>(q)];
  // Identifiability: the condition number of the Jacobian with unit-norm
  // columns (units removed, only collinearity left), and what its smallest
  // singular direction mixes.
  Eigen::VectorXd d(cols);
  for (Eigen::Index i = 0; i < cols; ++i) {
    const double nrm = J.col(i).norm();
    d(i) = nrm > 0.0 ? 1.0 / nrm : 0.0;
  }
  J = J * d.asDiagonal();
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(J);
  const Eigen::MatrixXd R = qr.matrixQR().topRows(cols).triangularView<Eigen::Upper>();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(R, Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  out.condition_number = sv(cols - 1) > 0.0 ? sv(0) / sv(cols - 1) : std::numeric_limits<double>::infinity();
  const auto unidentifiable = [&](const std::string& why) {
    std::string which;
    const Eigen::VectorXd v = svd.matrixV().col(cols - 1);
    for (std::size_t i = 0; i < np; ++i)
      if (std::fabs(v(static_cast<Eigen::Index>(i))) > 0.2 || d(static_cast<Eigen::Index>(i)) == 0.0)
        which += (which.empty() ? "" : ", ") + std::string(param_name(out.order[i] % kDims));
    throw ScenarioError(f.source, 0, 0, "",
                        "the log cannot identify the model: " + which + " cannot be told apart (" + why +
                            "); excite the axis with a varying command above the friction breakaway (eostab "
                            "excite), or estimate fewer terms");
  };
  for (Eigen::Index i = 0; i < d.size(); ++i)
    if (d(i) == 0.0)
      unidentifiable("the output does not depend on " +
                     std::string(param_name(out.order[static_cast<std::size_t>(i)] % kDims)));
  if (!(out.condition_number < 1e7)) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "condition number %.3g of the scaled Jacobian", out.condition_number);
    unidentifiable(buf);
  }

  // White residuals: C = D (RᵀR)⁻¹ D, the inverse of the scaled Gauss-Newton
  // information (what ceres::Covariance computes, from the same factor).
  const Eigen::MatrixXd Rinv =
      R.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(cols, cols));
  const Eigen::MatrixXd Cs = Rinv * Rinv.transpose();

  // Autocorrelated residuals (Newey-West): C S C with S the Bartlett-weighted
  // long-run covariance of the per-sample scores g_k = Σ_channels J_kᵀ r_k.
  std::vector<double> scores;  // N x np, row-major
  std::vector<std::size_t> starts;
  {
    Eigen::Index row = 0;
    std::size_t last_log = logs.size(), samples = 0;
    const int channels = (free.rate ? 1 : 0) + (free.angle ? 1 : 0);
    for (const Impl::Block& b : f.block_info) samples += b.k1 - b.k0;
    scores.assign(samples * np, 0.0);
    std::size_t k_all = 0;
    for (const Impl::Block& b : f.block_info) {
      if (b.log != last_log) {
        starts.push_back(k_all);
        last_log = b.log;
      }
      for (std::size_t k = b.k0; k < b.k1; ++k, ++k_all) {
        double* gk = scores.data() + k_all * np;
        for (int ch = 0; ch < channels; ++ch, ++row)
          for (std::size_t i = 0; i < np; ++i)
            gk[i] += J(row, static_cast<Eigen::Index>(i)) * residuals[static_cast<std::size_t>(row)];
      }
    }
  }
  const std::vector<std::vector<double>> S = long_run_covariance(scores, np, starts, out.hac_bandwidth);
  Eigen::MatrixXd Sm(cols, cols);
  for (Eigen::Index i = 0; i < cols; ++i)
    for (Eigen::Index j = 0; j < cols; ++j) Sm(i, j) = S[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
  const Eigen::MatrixXd Chac = Cs * Sm * Cs;
  out.covariance.assign(np, std::vector<double>(np, 0.0));
  out.covariance_hac.assign(np, std::vector<double>(np, 0.0));
  for (std::size_t i = 0; i < np; ++i)
    for (std::size_t j = 0; j < np; ++j) {
      const Eigen::Index a = static_cast<Eigen::Index>(i), b = static_cast<Eigen::Index>(j);
      out.covariance[i][j] = d(a) * Cs(a, b) * d(b);
      out.covariance_hac[i][j] = d(a) * Chac(a, b) * d(b);
    }
  return out;
}

OutputError output_error(const std::vector<Prepared>& logs, const Shape& shape, const Free& free,
                         const EquationError& start, const IdentOptions& options) {
  OutputErrorFit fit(logs, shape, free, start, options);
  const OutputErrorFit::Solve s = fit.solve(options.max_iterations, std::nullopt, 0.0, options.delay_max_s);
  if (!s.usable) {
    throw ScenarioError(logs.front().log->source, 0, 0, "",
                        "the output-error fit found no usable solution (" + s.message +
                            "); check the columns and units, or try --friction none / a shorter --delay-max");
  }
  return fit.finish();
}

std::array<double, 2> fit_initial_state(const Prepared& log, const Shape& shape, const Free& free,
                                        const Params<double>& p, std::array<double, 2> start, double sigma_rate,
                                        double sigma_angle) {
  quiet_solver_logging();
  std::vector<Prepared> one{log};
  one[0].estimation = true;
  Free fr = free;
  fr.rate = free.rate && log.has_rate;
  fr.angle = free.angle && log.has_angle;
  IdentOptions o;
  o.max_iterations = 50;
  OutputErrorFit::Impl f(one, shape, fr, o, false, true);
  f.st.g = {p.a, p.b, p.c, p.ds, p.vs, p.d0, p.tau};
  f.st.x0 = {start};
  f.scale_rate = std::isfinite(sigma_rate) && sigma_rate > 0.0 ? 1.0 / sigma_rate : 1.0;
  f.scale_angle = std::isfinite(sigma_angle) && sigma_angle > 0.0 ? 1.0 / sigma_angle : 1.0;
  const OutputErrorFit::Solve s = f.solve(50, std::nullopt, 0.0, 0.0);
  if (!s.usable)
    throw ScenarioError(log.log->source, 0, 0, "",
                        "the identified model diverges on this validation log (" + s.message + ")");
  return f.st.x0[0];
}

}  // namespace eostab::ident::detail

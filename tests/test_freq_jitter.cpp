// PSD base-motion profiles (parsing, interpolation, exact integral), their
// seeded synthesis (PSD within 1 dB by octave band, RMS within 2 % of the
// integral), the LOS jitter metrics and the jitter engine.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "eostab/analysis/run.hpp"
#include "eostab/analysis/sweep.hpp"
#include "eostab/freq/jitter.hpp"
#include "eostab/io/output.hpp"
#include "eostab/signal/spectrum.hpp"
#include "eostab/sim/base_motion.hpp"
#include "eostab/sim/scenario.hpp"
#include "eostab/analysis/run_json.hpp"

using namespace eostab;

namespace {
std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
std::string profile_path() { return std::string(EOSTAB_SCENARIO_DIR) + "/profiles/uav-vibration.csv"; }

std::string parse_error(const std::string& text) {
  try {
    (void)parse_psd_profile_csv(text, "p.csv");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(PsdProfile, ParsesRateAndAngleProfiles) {
  const PsdProfile r = parse_psd_profile_csv("# c\nfrequency_hz,psd_rad2_s2_per_hz\n1,2e-6\n10,2e-6\n", "r.csv");
  EXPECT_FALSE(r.given_as_angle);
  EXPECT_DOUBLE_EQ(r.at(5.0), 2e-6);
  EXPECT_DOUBLE_EQ(r.at(0.5), 0.0);  // zero outside
  EXPECT_NEAR(r.integral(1.0, 10.0), 18e-6, 1e-18);
  // An angle PSD S_θ becomes S_ω = (2πf)² S_θ.
  const PsdProfile a = parse_psd_profile_csv("frequency_hz,psd_rad2_per_hz\n1,1e-8\n2,1e-8\n", "a.csv");
  EXPECT_TRUE(a.given_as_angle);
  const double w = 2 * std::numbers::pi;
  EXPECT_NEAR(a.at(1.0), w * w * 1e-8, 1e-20);
  EXPECT_NEAR(a.at(2.0), 4 * w * w * 1e-8, 1e-20);
  // Between them a power law of slope 2 on log-log (S_θ flat times f²), also at 1.5 Hz:
  EXPECT_NEAR(a.at(1.5), 2.25 * w * w * 1e-8, 1e-18);
}

TEST(PsdProfile, BadRowsAreRefusedWithTheirLine) {
  EXPECT_NE(parse_error("frequency_hz,psd\n1,1\n2,1\n").find("p.csv:1: header must be"), std::string::npos);
  EXPECT_NE(parse_error("frequency_hz,psd_rad2_s2_per_hz\n1,1e-6\n3,1e-6\n3,2e-6\n")
                .find("p.csv:4: frequency_hz must increase strictly (got 3 after 3)"),
            std::string::npos);
  EXPECT_NE(parse_error("frequency_hz,psd_rad2_s2_per_hz\n1,1e-6\n2,-1e-6\n")
                .find("p.csv:3: the PSD must be >= 0 (got -1e-06)"),
            std::string::npos);
  EXPECT_NE(
      parse_error("frequency_hz,psd_rad2_s2_per_hz\n-1,1e-6\n2,1e-6\n").find("p.csv:2: frequency_hz must be >= 0"),
      std::string::npos);
  EXPECT_NE(parse_error("frequency_hz,psd_rad2_s2_per_hz\n1,abc\n").find("p.csv:2: expected two numbers"),
            std::string::npos);
  EXPECT_NE(parse_error("frequency_hz,psd_rad2_s2_per_hz\n1,nan\n2,1\n").find("p.csv:2: expected finite numbers"),
            std::string::npos);
  EXPECT_NE(parse_error("frequency_hz,psd_rad2_s2_per_hz\n1,1e-6\n").find("at least two rows"), std::string::npos);
  EXPECT_NE(parse_error("frequency_hz,psd_rad2_s2_per_hz\n1,0\n2,0\n").find("every PSD value is zero"),
            std::string::npos);
}

TEST(PsdProfile, IntegralIsExactForTheLogLogInterpolation) {
  const PsdProfile p = parse_psd_profile_csv(slurp(profile_path()), "uav.csv");
  // Simpson's rule on a fine grid of each segment against the closed form.
  double simpson = 0.0;
  for (std::size_t j = 1; j < p.frequency_hz.size(); ++j) {
    const double a = p.frequency_hz[j - 1], b = p.frequency_hz[j];
    const int n = 20000;
    const double h = (b - a) / n;
    double s = p.at(a) + p.at(b);
    for (int i = 1; i < n; ++i) s += (i % 2 ? 4.0 : 2.0) * p.at(a + i * h);
    simpson += s * h / 3.0;
  }
  const double exact = p.integral(p.frequency_hz.front(), p.frequency_hz.back());
  EXPECT_NEAR(exact / simpson, 1.0, 1e-9);
  EXPECT_NEAR(p.rms_rad_s(), std::sqrt(exact), 1e-15);
  EXPECT_DOUBLE_EQ(p.highest_nonzero_hz(), 450.0);
}

TEST(PsdSynthesis, MatchesTheProfileByOctaveBandAndInRms) {
  const PsdProfile p = parse_psd_profile_csv(slurp(profile_path()), "uav.csv");
  const double T = 1e-4;
  const std::vector<double> x = synthesize_psd(p, T, 200.0, 42);  // 2^21 samples, Δf = 0.0048 Hz
  ASSERT_EQ(x.size(), std::size_t{1} << 21);
  // Over the whole record the mean square is Σ S(f_k) Δf exactly (orthogonal lines) ...
  double sq = 0.0;
  for (double v : x) sq += v * v;
  const double df = 1.0 / (static_cast<double>(x.size()) * T);
  double sum = 0.0;
  for (std::size_t k = 1; k < x.size() / 2; ++k) sum += p.at(static_cast<double>(k) * df) * df;
  EXPECT_NEAR(sq / static_cast<double>(x.size()) / sum, 1.0, 1e-10);
  // ... the rectangle rule of ∫ S df: within 2 %.
  const double rms = std::sqrt(sq / static_cast<double>(x.size()));
  std::printf("[psd synthesis] RMS %.6g rad/s, profile %.6g rad/s (%.3g %%)\n", rms, p.rms_rad_s(),
              100 * (rms / p.rms_rad_s() - 1));
  EXPECT_NEAR(rms / p.rms_rad_s(), 1.0, 0.02);
  // Welch PSD against the profile, averaged over octave bands: within 1 dB.
  const signal::Spectrum s = signal::welch(x, 1.0 / T, 1 << 18);  // Δf = 0.038 Hz, 15 segments
  const std::vector<freq::OctaveBand> bands = freq::octave_bands(p, s);
  ASSERT_GE(bands.size(), 11u);
  EXPECT_NEAR(bands.front().f_lo_hz, 8.0 / (std::pow(2.0, 18) * T), 1e-12);  // from 8 Welch bins up (0.2 Hz lies below)
  for (const freq::OctaveBand& b : bands) {
    std::printf("[psd synthesis] %7.3g-%7.3g Hz: profile %.4g, synthesised %.4g, %+.3f dB\n", b.f_lo_hz, b.f_hi_hz,
                b.profile_mean, b.synthesized_mean, b.error_db);
    EXPECT_LE(std::fabs(b.error_db), 1.0) << b.f_lo_hz << "-" << b.f_hi_hz << " Hz";
  }
}

TEST(PsdSynthesis, IsSeededAndRefusesTooLongRecords) {
  const PsdProfile p = parse_psd_profile_csv("frequency_hz,psd_rad2_s2_per_hz\n1,1e-6\n100,1e-6\n", "f.csv");
  const std::vector<double> a = synthesize_psd(p, 1e-3, 5.0, 1);
  EXPECT_EQ(a, synthesize_psd(p, 1e-3, 5.0, 1));
  EXPECT_NE(a, synthesize_psd(p, 1e-3, 5.0, 2));
  EXPECT_THROW((void)synthesize_psd(p, 1e-6, 100.0, 1), std::logic_error);  // 1e8 samples > 2^23
}

TEST(PsdBaseMotion, ScenarioLoadsTheProfileAndChecksItsBand) {
  const std::string dir = EOSTAB_SCENARIO_DIR;
  const Scenario sc = load_scenario_file(dir + "/jitter.toml");
  ASSERT_EQ(sc.base_motion.kind, BaseMotionKind::kPsd);
  ASSERT_TRUE(sc.base_motion.psd);
  // The synthesis needs 1/(2 T) above the profile's 450 Hz: T = 2 ms is refused, naming the key.
  try {
    (void)load_scenario_file(dir + "/jitter.toml", {"base_motion.sample_period_s=2e-3"});
    FAIL() << "accepted a profile above the synthesis Nyquist rate";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key(), "base_motion.sample_period_s");
    EXPECT_NE(std::string(e.what()).find("reaches 450 Hz"), std::string::npos) << e.what();
  }
  // The base-rate check over the run: RMS close to the profile's (a 12 s run of a
  // record whose lowest line is 0.06 Hz: within 10 %), octave bands within 1.5 dB.
  const freq::BaseMotionCheck c = freq::check_base_motion(sc);
  ASSERT_TRUE(c.available);
  EXPECT_NEAR(c.synthesized_rms_rad_s / c.profile_rms_rad_s, 1.0, 0.1);
  for (const freq::OctaveBand& b : c.bands) EXPECT_LE(std::fabs(b.error_db), 1.5) << b.f_lo_hz;
}

TEST(LosMetrics, RmsPeakAndMeanOverTheLastWindow) {
  // e = c + A sin(2π t) on [0, 10] s at 1 kHz, window the last 4 s (4 whole periods):
  // RMS of e - ē = A/√2, peak A, mean c (µrad).
  Trace tr;
  const double c = 2e-6, A = 5e-6;
  for (int i = 0; i <= 10000; ++i) {
    const double t = i * 1e-3;
    tr.t_s.push_back(t);
    const double e = (t < 5.0 ? 1e-3 : 0.0) + c + A * std::sin(2 * std::numbers::pi * t);  // a transient before 5 s
    tr.error_rad.push_back(e);
    tr.theta_rad.push_back(e);
    tr.theta_ref_rad.push_back(0.0);
    tr.omega_rad_s.push_back(0.0);
    tr.u_V.push_back(0.0);
    tr.s.push_back(0.0);
    tr.d.push_back(0.0);
    tr.d_hat.push_back(0.0);
    tr.gamma.push_back(0.0);
  }
  MetricsOptions o;
  o.step_response = false;
  EXPECT_FALSE(compute_metrics(tr, o).los_rms_urad.has_value());  // only when asked
  o.los_window_s = 4.0;
  const Metrics m = compute_metrics(tr, o);
  ASSERT_TRUE(m.los_rms_urad && m.los_peak_urad && m.los_mean_urad);
  // 4001 samples: the duplicated end point shifts the mean and RMS by O(1/4000).
  EXPECT_NEAR(*m.los_rms_urad, 1e6 * A / std::sqrt(2.0), 1e-3 * 1e6 * A);
  EXPECT_NEAR(*m.los_peak_urad, 1e6 * A, 1e-3 * 1e6 * A);
  EXPECT_NEAR(*m.los_mean_urad, 1e6 * c, 1e-3 * 1e6 * A);
}

// Eq. (J1) against closed forms. A ramp x_i = i over n = M L samples: Welch's
// segments start L/2 apart (J = 2M − 1 of them), so their means are
// m_j − x̄ = (L/2)(j − (M − 1)), whose mean square is (L/2)² (J² − 1)/12, and
// σ² = (n² − 1)/12: share = L² M (M − 1)/(M² L² − 1).
TEST(VarianceBelowFirstBin, RampMatchesTheClosedForm) {
  for (const std::size_t L : {16u, 256u, 1024u})
    for (const std::size_t M : {1u, 2u, 4u, 7u}) {
      const std::size_t n = M * L;
      std::vector<double> x(n);
      for (std::size_t i = 0; i < n; ++i) x[i] = 5.0 + static_cast<double>(i);  // a DC offset changes nothing
      const double l = static_cast<double>(L), m = static_cast<double>(M);
      const double exact = l * l * m * (m - 1.0) / (m * m * l * l - 1.0);
      EXPECT_NEAR(signal::variance_share_below_first_bin(x, L), exact, 1e-12) << L << " " << M;
    }
  // M = 4, L = 1024: 1024² · 12 / (16 · 1024² − 1) = 0.7500000447
  std::vector<double> x(4096);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<double>(i);
  EXPECT_NEAR(signal::variance_share_below_first_bin(x, 1024), 12.0 * 1048576.0 / (16.0 * 1048576.0 - 1.0), 1e-14);
}

// A sine of one period over the window (far below the first bin 1/(L T)):
// the means are the Dirichlet kernel, m_j = sin(2π(jL/2 + (L−1)/2)/n) ·
// sin(πL/n)/(L sin(π/n)), and σ² = 1/2 exactly for a whole period. A sine of
// a whole number of periods per segment is resolved: its share is 0.
TEST(VarianceBelowFirstBin, VeryLowAndResolvedSinesMatchTheirClosedForms) {
  const std::size_t n = 8192, L = 512;
  std::vector<double> slow(n), fast(n);
  for (std::size_t i = 0; i < n; ++i) {
    slow[i] = std::sin(2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(n));
    fast[i] = std::sin(2.0 * std::numbers::pi * 3.0 * static_cast<double>(i) / static_cast<double>(L) + 0.7);
  }
  const double dn = static_cast<double>(n), dl = static_cast<double>(L);
  const double kernel = std::sin(std::numbers::pi * dl / dn) / (dl * std::sin(std::numbers::pi / dn));
  const std::size_t J = 2 * n / L - 1;
  double ms = 0.0;
  for (std::size_t j = 0; j < J; ++j) {
    const double m = std::sin(2.0 * std::numbers::pi * (static_cast<double>(j) * dl / 2.0 + (dl - 1.0) / 2.0) / dn) * kernel;
    ms += m * m;
  }
  const double exact = ms / static_cast<double>(J) / 0.5;
  EXPECT_GT(exact, 0.9);  // nearly all of it: one period is far below the first bin at n/L = 16 periods
  EXPECT_NEAR(signal::variance_share_below_first_bin(slow, L), exact, 1e-12);
  EXPECT_LT(signal::variance_share_below_first_bin(fast, L), 1e-28);
  // Constant: no variance, no share; a bad segment is refused as welch() refuses it.
  EXPECT_EQ(signal::variance_share_below_first_bin(std::vector<double>(64, 3.0), 16), 0.0);
  EXPECT_THROW((void)signal::variance_share_below_first_bin(slow, 100), OptionError);
}

TEST(Jitter, EngineAgreesWithTheMetricsAndItsOwnPsd) {
  const Scenario sc = load_scenario_file(std::string(EOSTAB_SCENARIO_DIR) + "/jitter.toml",
                                         {"duration_s=6", "metrics.transient_s=1", "metrics.los_window_s=5"});
  freq::JitterSettings st;
  st.controllers = {"smc", "pid"};
  st.jobs = 2;
  const freq::JitterReport rep = freq::analyze_jitter(sc, st);
  ASSERT_EQ(rep.controllers.size(), 2u);
  EXPECT_DOUBLE_EQ(rep.window_s, 5.0);
  const ScenarioRun run = run_scenario(sc, 2);
  for (const freq::ControllerJitter& j : rep.controllers) {
    ASSERT_FALSE(j.diverged) << j.message;
    const ControllerRun* r = nullptr;
    for (const ControllerRun& x : run.runs)
      if (x.result.controller == j.controller) r = &x;
    ASSERT_NE(r, nullptr);
    // The same window and definition as the metrics of `compare`.
    EXPECT_NEAR(j.rms_urad, *r->metrics.los_rms_urad, 1e-9 * j.rms_urad);
    EXPECT_NEAR(j.peak_urad, *r->metrics.los_peak_urad, 1e-9 * j.peak_urad);
    EXPECT_TRUE(metrics_json(*r).contains("los_rms_urad"));
    // Welch's PSD accounts for most of the jitter's variance: all of it but
    // what lies below its first bins (each segment's mean is removed) and the
    // estimate's scatter.
    EXPECT_GT(j.cumulative_rms_urad.back() / j.rms_urad, 0.8) << j.controller;
    EXPECT_LT(j.cumulative_rms_urad.back() / j.rms_urad, 1.05) << j.controller;
    // The share below the first bin is eq. (J1) on the same window and segment.
    EXPECT_GE(j.variance_share_below_first_bin, 0.0);
    EXPECT_LT(j.variance_share_below_first_bin, 1.0);
    // What the PSD accounts for and what lies below its first bin make up the variance, to the estimate's scatter.
    const double psd_share = std::pow(j.cumulative_rms_urad.back() / j.rms_urad, 2);
    EXPECT_NEAR(psd_share + j.variance_share_below_first_bin, 1.0, 0.1) << j.controller;
  }
  // --segment-s: the longest power of two of trace samples not longer than it.
  freq::JitterSettings longer = st;
  longer.controllers = {"pid"};
  longer.segment_s = 2.5;
  const freq::JitterReport lr = freq::analyze_jitter(sc, longer);
  const double T = sc.simulation.log_period_s;
  std::size_t want = 16;
  while (static_cast<double>(2 * want) * T <= 2.5 + 1e-12) want *= 2;
  EXPECT_EQ(lr.controllers.at(0).psd.segment, want);
  EXPECT_NEAR(lr.controllers.at(0).psd.frequency_hz.at(1), 1.0 / (static_cast<double>(want) * T), 1e-12);
  const auto refused = [&](double seconds, std::size_t samples) -> std::string {
    freq::JitterSettings b;
    b.segment_s = seconds;
    b.segment = samples;
    try {
      (void)freq::analyze_jitter(sc, b);
    } catch (const OptionError& e) {
      return e.key() + ": " + e.message();
    }
    return "";
  };
  EXPECT_EQ(refused(10.0, 0).rfind("segment_s: expected from 16 trace samples", 0), 0u) << refused(10.0, 0);
  EXPECT_NE(refused(10.0, 0).find("(got 10)"), std::string::npos);
  EXPECT_EQ(refused(15.5 * T, 0).rfind("segment_s: expected from 16 trace samples", 0), 0u);
  EXPECT_EQ(refused(std::nan(""), 0).rfind("segment_s: expected a duration > 0 [s]", 0), 0u);
  EXPECT_EQ(refused(1.0, 256).rfind("segment_s: give the segment in samples or in seconds, not both", 0), 0u);
  freq::JitterSettings bad;
  bad.window_s = 10.0;  // longer than the 6 s run
  EXPECT_THROW((void)freq::analyze_jitter(sc, bad), OptionError);
  bad.window_s = 1.0;
  bad.segment = 100;  // not a power of two
  EXPECT_THROW((void)freq::analyze_jitter(sc, bad), OptionError);
}

TEST(Jitter, SweepsReportTheLosMetricsLikeAnyOther) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("eostab-los-sweep-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    std::ofstream out(dir / "sweep.toml");
    out << "[sweep]\nname = \"los\"\nscenario = \"" << EOSTAB_SCENARIO_DIR << "/jitter.toml\"\nruns = 2\nseed = 5\n"
        << "envelope_points = 0\nset = [\"duration_s = 3\", \"metrics.transient_s = 1\", \"metrics.los_window_s = "
           "2\"]\n"
        << "[[vary]]\nkey = \"friction.coulomb_Nm\"\nrelative = 0.5\n";
  }
  const sweep::SweepSpec spec = sweep::load_sweep_file((dir / "sweep.toml").string());
  const nlohmann::json rec = sweep::run_record(spec, 0);
  fs::remove_all(dir);
  ASSERT_TRUE(rec.contains("controllers")) << rec.dump();
  for (const char* c : {"i-nftsmc", "nftsmc-fixed", "smc", "pid"}) {
    EXPECT_TRUE(rec["controllers"][c]["los_rms_urad"].is_number()) << c;
    EXPECT_TRUE(rec["controllers"][c]["los_peak_urad"].is_number()) << c;
  }
}

// eostab_record_replay: records the QEMU replay vectors from a host simulation.
//
//   eostab_record_replay SCENARIO.toml OUT.c [--max-ticks N]
//
// For every controller of the scenario: run the host simulator (double plant,
// double controller, as `eostab run` does), keep the measurement and reference
// at each control tick, round them to float, and feed them through the C API
// (core::Controller<float>, the code the firmware runs) to get the host float
// command. Writes a C source with the parameters, the inputs and the expected
// commands as exact hexadecimal float literals (replay_vectors.h layout).
#include <algorithm>
#include <cctype>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "eostab/eostab_ctrl.h"
#include "eostab/sim/scenario.hpp"
#include "eostab/sim/simulator.hpp"

namespace {

eostab_ctrl_params to_c_params(const eostab::core::ControllerParams<double>& d, double period_s) {
  eostab_ctrl_params p{};
  (void)eostab_ctrl_default_params(&p, static_cast<int>(d.kind));
  const auto f = [](double v) { return static_cast<float>(v); };
  p.kind = static_cast<int>(d.kind);
  p.control_period_s = f(period_s);
  p.output_limit_V = f(d.output_limit_V);
  p.model_a_per_s = f(d.model.a_per_s);
  p.model_b_rad_s2_per_V = f(d.model.b_rad_s2_per_V);
  p.use_observer = d.use_observer ? 1 : 0;
  p.observer_gain_per_s = f(d.observer.gain_per_s);
  p.observer_discretization = static_cast<int>(d.observer.discretization);
  p.alpha = f(d.nftsmc.alpha);
  p.beta = f(d.nftsmc.beta);
  p.g = d.nftsmc.g;
  p.h = d.nftsmc.h;
  p.p = d.nftsmc.p;
  p.q = d.nftsmc.q;
  p.epsilon = f(d.nftsmc.epsilon);
  p.k_per_s = f(d.nftsmc.k_per_s);
  p.n_rad_s3 = f(d.nftsmc.n_rad_s3);
  p.f_rad_s2 = f(d.nftsmc.f_rad_s2);
  p.sigma_threshold = f(d.nftsmc.sigma_threshold);
  p.nftsmc_switching = static_cast<int>(d.nftsmc.switching);
  p.nftsmc_boundary_layer = f(d.nftsmc.boundary_layer);
  p.smc_c_per_s = f(d.smc.c_per_s);
  p.smc_switching_gain = f(d.smc.switching_gain);
  p.smc_reaching_rate_per_s = f(d.smc.reaching_rate_per_s);
  p.smc_switching = static_cast<int>(d.smc.switching);
  p.smc_boundary_layer = f(d.smc.boundary_layer);
  p.pid_angle_kp = f(d.pid.angle_kp);
  p.pid_angle_ki = f(d.pid.angle_ki);
  p.pid_rate_kp = f(d.pid.rate_kp);
  p.pid_rate_ki = f(d.pid.rate_ki);
  p.pid_rate_kd = f(d.pid.rate_kd);
  p.pid_rate_limit_rad_s = f(d.pid.rate_limit_rad_s);
  p.pid_derivative_filter_s = f(d.pid.derivative_filter_s);
  p.pid_rate_feedforward = d.pid.rate_feedforward ? 1 : 0;
  return p;
}

// Exact C literal of a float: hexadecimal, with the `f` suffix.
std::string lit(float v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%af", static_cast<double>(v));
  return buf;
}

std::string c_ident(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) ? c : '_');
  return out;
}

struct Case {
  std::string name;
  eostab_ctrl_params params;
  std::vector<float> rows;  // 6 per tick
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s SCENARIO.toml OUT.c [--max-ticks N]\n", argv[0]);
    return 2;
  }
  const std::string scenario_path = argv[1];
  const std::string out_path = argv[2];
  std::size_t max_ticks = 0;  // 0 = all
  for (int i = 3; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--max-ticks") == 0) max_ticks = std::strtoull(argv[i + 1], nullptr, 10);
  }
  try {
    const eostab::Scenario sc = eostab::load_scenario_file(scenario_path);
    const double period_s = sc.simulation.control_period_s;
    std::vector<Case> cases;
    for (const auto& spec : sc.controllers) {
      if (spec.replay) continue;  // an open-loop command file, not a firmware controller
      std::vector<eostab::ControlTick> ticks;
      eostab::SimOptions opt{};
      opt.ticks = &ticks;
      (void)eostab::simulate(sc, spec, opt);
      Case c{spec.name, to_c_params(spec.params, period_s), {}};
      eostab_ctrl ctrl{};
      const eostab_ctrl_error err = eostab_ctrl_init(&ctrl, &c.params);
      if (err != EOSTAB_CTRL_OK) {
        std::fprintf(stderr, "%s: controller %s: %s\n", scenario_path.c_str(), spec.name.c_str(),
                     eostab_ctrl_error_name(err));
        return 1;
      }
      const std::size_t n = max_ticks ? std::min(max_ticks, ticks.size()) : ticks.size();
      c.rows.reserve(6 * n);
      for (std::size_t k = 0; k < n; ++k) {
        const auto& t = ticks[k];
        const float in[5] = {static_cast<float>(t.measurement.theta_rad), static_cast<float>(t.measurement.omega_rad_s),
                             static_cast<float>(t.reference.theta_rad), static_cast<float>(t.reference.omega_rad_s),
                             static_cast<float>(t.reference.alpha_rad_s2)};
        const float u = eostab_ctrl_step(&ctrl, in[0], in[1], in[2], in[3], in[4]);
        c.rows.insert(c.rows.end(), in, in + 5);
        c.rows.push_back(u);
      }
      cases.push_back(std::move(c));
    }

    std::FILE* f = std::fopen(out_path.c_str(), "w");
    if (f == nullptr) {
      std::perror(out_path.c_str());
      return 1;
    }
    std::fprintf(f, "/* Generated by eostab_record_replay from %s. Do not edit. */\n", scenario_path.c_str());
    std::fprintf(f, "#include \"replay_vectors.h\"\n\n");
    std::string src;
    for (char ch : scenario_path) {
      if (ch == '"' || ch == '\\') src += '\\';
      src += ch;
    }
    std::fprintf(f, "const char eostab_replay_source[] = \"%s\";\n\n", src.c_str());
    for (const Case& c : cases) {
      std::fprintf(f, "static const eostab_replay_tick ticks_%s[%zu] = {\n", c_ident(c.name).c_str(),
                   c.rows.size() / 6 ? c.rows.size() / 6 : 1);
      for (std::size_t k = 0; k + 5 < c.rows.size(); k += 6) {
        std::fprintf(f, "  {%s, %s, %s, %s, %s, %s},\n", lit(c.rows[k]).c_str(), lit(c.rows[k + 1]).c_str(),
                     lit(c.rows[k + 2]).c_str(), lit(c.rows[k + 3]).c_str(), lit(c.rows[k + 4]).c_str(),
                     lit(c.rows[k + 5]).c_str());
      }
      std::fprintf(f, "};\n\n");
    }
    std::fprintf(f, "const eostab_replay_case eostab_replay_cases[%zu] = {\n",
                 cases.empty() ? std::size_t{1} : cases.size());
    for (const Case& c : cases) {
      const eostab_ctrl_params& p = c.params;
      std::fprintf(f, "  {\"%s\",\n   {", c.name.c_str());
      std::fprintf(f, ".kind = %d, .control_period_s = %s, .output_limit_V = %s,\n", p.kind,
                   lit(p.control_period_s).c_str(), lit(p.output_limit_V).c_str());
      std::fprintf(f, "    .model_a_per_s = %s, .model_b_rad_s2_per_V = %s,\n", lit(p.model_a_per_s).c_str(),
                   lit(p.model_b_rad_s2_per_V).c_str());
      std::fprintf(f, "    .use_observer = %d, .observer_gain_per_s = %s, .observer_discretization = %d,\n",
                   p.use_observer, lit(p.observer_gain_per_s).c_str(), p.observer_discretization);
      std::fprintf(f, "    .alpha = %s, .beta = %s, .g = %d, .h = %d, .p = %d, .q = %d,\n", lit(p.alpha).c_str(),
                   lit(p.beta).c_str(), p.g, p.h, p.p, p.q);
      std::fprintf(f, "    .epsilon = %s, .k_per_s = %s, .n_rad_s3 = %s, .f_rad_s2 = %s,\n", lit(p.epsilon).c_str(),
                   lit(p.k_per_s).c_str(), lit(p.n_rad_s3).c_str(), lit(p.f_rad_s2).c_str());
      std::fprintf(f, "    .sigma_threshold = %s, .nftsmc_switching = %d, .nftsmc_boundary_layer = %s,\n",
                   lit(p.sigma_threshold).c_str(), p.nftsmc_switching, lit(p.nftsmc_boundary_layer).c_str());
      std::fprintf(f, "    .smc_c_per_s = %s, .smc_switching_gain = %s, .smc_reaching_rate_per_s = %s,\n",
                   lit(p.smc_c_per_s).c_str(), lit(p.smc_switching_gain).c_str(),
                   lit(p.smc_reaching_rate_per_s).c_str());
      std::fprintf(f, "    .smc_switching = %d, .smc_boundary_layer = %s,\n", p.smc_switching,
                   lit(p.smc_boundary_layer).c_str());
      std::fprintf(f, "    .pid_angle_kp = %s, .pid_angle_ki = %s, .pid_rate_kp = %s, .pid_rate_ki = %s,\n",
                   lit(p.pid_angle_kp).c_str(), lit(p.pid_angle_ki).c_str(), lit(p.pid_rate_kp).c_str(),
                   lit(p.pid_rate_ki).c_str());
      std::fprintf(f, "    .pid_rate_kd = %s, .pid_rate_limit_rad_s = %s, .pid_derivative_filter_s = %s,\n",
                   lit(p.pid_rate_kd).c_str(), lit(p.pid_rate_limit_rad_s).c_str(),
                   lit(p.pid_derivative_filter_s).c_str());
      std::fprintf(f, "    .pid_rate_feedforward = %d},\n", p.pid_rate_feedforward);
      std::fprintf(f, "   %zuu, ticks_%s},\n", c.rows.size() / 6, c_ident(c.name).c_str());
    }
    std::fprintf(f, "};\nconst uint32_t eostab_replay_case_count = %zuu;\n\n", cases.size());

    // libm probe: powf at the law's four exponents (as the core forms them,
    // float(g)/float(h) etc.) over |x| from 1e-6 to 1e2, host (glibc) values.
    const float exps[4] = {5.0f / 3.0f, 2.0f / 3.0f, 7.0f / 5.0f, 3.0f / 5.0f};
    constexpr int kPerExp = 256;
    std::fprintf(f, "const eostab_replay_pow_probe eostab_replay_pow_probes[%d] = {\n", 4 * kPerExp);
    for (float r : exps) {
      for (int i = 0; i < kPerExp; ++i) {
        const float x = static_cast<float>(std::pow(10.0, -6.0 + 8.0 * i / (kPerExp - 1)));
        const float y = std::pow(x, r);  // std::pow(float, float): glibc powf
        std::fprintf(f, "  {%s, %s, %s},\n", lit(x).c_str(), lit(r).c_str(), lit(y).c_str());
      }
    }
    std::fprintf(f, "};\nconst uint32_t eostab_replay_pow_probe_count = %du;\n", 4 * kPerExp);
    std::fclose(f);
    std::size_t total = 0;
    for (const Case& c : cases) total += c.rows.size() / 6;
    std::printf("eostab_record_replay: %zu controllers, %zu ticks -> %s\n", cases.size(), total, out_path.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "eostab_record_replay: %s\n", e.what());
    return 1;
  }
}

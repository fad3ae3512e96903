#include "eostab/freq/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "eostab/io/output.hpp"
#include "eostab/io/plot.hpp"
#include "eostab/io/provenance.hpp"
#include "eostab/io/style.hpp"
#include "eostab/io/text.hpp"

namespace eostab::freq {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string g(double v, int digits = 10) {
  if (std::isnan(v)) return "nan";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}
json opt(const std::optional<double>& v) { return v && std::isfinite(*v) ? json(*v) : json(nullptr); }
json finite(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
// A figure in the transaction: NAME.png and NAME.svg, one panel or stacked.
void stage_figure(io::OutputTransaction& tx, const std::vector<Figure>& panels, const std::string& title,
                  const std::string& name) {
  if (panels.size() == 1) add_figure(panels.front(), tx, name);
  else add_figure_stack(panels, title, tx, name);
}

json point_json(const FrequencyPoint& p) {
  return {{"requested_hz", p.requested_hz},
          {"frequency_hz", p.frequency_hz},
          {"gain_db", finite(p.gain_db)},
          {"phase_deg", finite(p.phase_deg)},
          {"coherence", finite(p.coherence)},
          {"thd", finite(p.thd)},
          {"status", name(p.status)},
          {"message", p.message},
          {"settle_s", p.settle_s},
          {"periods", p.periods},
          {"samples", p.samples},
          {"settle_change", finite(p.settle_change)},
          {"runs", p.runs}};
}

json settings_json(const SweepSettings& s) {
  return {{"settle_periods", s.settle_periods},
          {"settle_min_s", s.settle_min_s},
          {"measure_periods", s.measure_periods},
          {"measure_min_s", s.measure_min_s},
          {"settle_tolerance", s.settle_tolerance},
          {"max_settle_doublings", s.max_settle_doublings},
          {"harmonics", s.harmonics},
          {"keep_scenario_inputs", s.keep_scenario_inputs}};
}

std::string response_title(const FrequencyResponse& r, bool several) {
  return several ? r.controller + " A=" + g(r.amplitude, 4) : r.controller;
}

}  // namespace

std::string frf_csv(const std::vector<FrequencyPoint>& points) {
  std::string out = std::string(kFrfCsvHeader) + "\n";
  for (const FrequencyPoint& p : points) {
    out += g(p.frequency_hz, 12);
    if (p.valid()) {
      for (double v : {p.gain_db, p.phase_deg, p.coherence, p.thd}) {
        out += ',';
        out += g(v, 12);
      }
      out += '\n';
    } else {
      out += ",nan,nan,nan,nan\n";
    }
  }
  return out;
}

std::string frf_file_name(const std::string& controller, double amplitude, bool several) {
  return several ? controller + ".a" + g(amplitude, 6) + ".frf.csv" : controller + ".frf.csv";
}

json frf_json(const Scenario& sc, const SteppedSineRequest& rq, const std::vector<FrequencyResponse>& rs) {
  json j;
  j["provenance"] = provenance("eostab.frf", 1, &sc);
  j["scenario"] = sc.name;
  j["source"] = sc.source;
  j["input"] = {{"kind", name(rq.input)}, {"unit", unit(rq.input)}};
  j["output"] = {{"kind", name(rq.output)}, {"unit", unit(rq.output)}};
  const double T =
      static_cast<double>(std::max<long long>(1, std::llround(sc.simulation.control_period_s / sc.simulation.dt_s))) *
      sc.simulation.dt_s;
  j["control_rate_hz"] = 1.0 / T;
  j["settings"] = settings_json(rq.settings);
  j["amplitudes"] = rq.amplitudes;
  j["csv_header"] = kFrfCsvHeader;
  const bool several = rq.amplitudes.size() > 1;
  json ctrls = json::object();
  for (const FrequencyResponse& r : rs) {
    json a;
    a["amplitude"] = r.amplitude;
    a["file"] = frf_file_name(r.controller, r.amplitude, several);
    json pts = json::array();
    int diverged = 0, unsettled = 0;
    for (const FrequencyPoint& p : r.points) {
      pts.push_back(point_json(p));
      diverged += p.status == PointStatus::kDiverged;
      unsettled += p.status == PointStatus::kUnsettled;
    }
    a["points"] = pts;
    a["diverged_points"] = diverged;
    a["unsettled_points"] = unsettled;
    const DerivedFigures d = derive_figures(r, rq.input, rq.output);
    json der;
    der["peak_gain_db"] = opt(d.peak_gain_db);
    der["peak_gain_hz"] = opt(d.peak_gain_hz);
    if (rq.input == Input::kReference && rq.output == Output::kAngle) {
      der["bandwidth_hz"] = opt(d.bandwidth_hz);
      der["low_frequency_gain_db"] = opt(d.low_frequency_gain_db);
    }
    if (rq.input == Input::kReference && rq.output == Output::kError) {
      der["peak_sensitivity"] = opt(d.peak_sensitivity);
      der["peak_sensitivity_db"] = opt(d.peak_sensitivity_db);
      der["peak_sensitivity_hz"] = opt(d.peak_sensitivity_hz);
      der["sensitivity_crossover_hz"] = opt(d.sensitivity_crossover_hz);
    }
    if (rq.input == Input::kBaseRate) {
      json iso = json::array();
      for (const DerivedFigures::Isolation& i : d.isolation)
        iso.push_back({{"frequency_hz", i.frequency_hz},
                       {"isolation_db", opt(i.isolation_db)},
                       {"coherence", finite(i.coherence)},
                       {"status", name(i.status)},
                       {"message", i.message}});
      der["isolation"] = iso;
      der["isolation_definition"] =
          rq.output == Output::kCommand
              ? "none for the command output"
              : "20 log10 |omega/omega_base| (angle and error outputs: |j w theta/omega_base|), "
                "measured exactly at each frequency";
    }
    a["derived"] = der;
    ctrls[r.controller].push_back(a);
  }
  j["controllers"] = ctrls;
  return j;
}

void write_frf_outputs(io::OutputTransaction& tx, const Scenario& sc, const SteppedSineRequest& rq,
                       const std::vector<FrequencyResponse>& rs, bool figures) {
  const bool several = rq.amplitudes.size() > 1;
  const nlohmann::json block = provenance(kFrfPointsFormat, kFrfPointsFormatVersion, &sc);
  for (const FrequencyResponse& r : rs)
    write_csv_with_provenance(tx, frf_file_name(r.controller, r.amplitude, several), frf_csv(r.points), block);
  tx.write_file("frf.json", frf_json(sc, rq, rs).dump(2) + "\n");
  if (!figures) return;
  Figure mag, ph;
  const std::string pair = std::string(name(rq.output)) + " / " + name(rq.input);
  mag.title = "gain";
  mag.xlabel = "frequency f [Hz]";
  mag.ylabel = std::string("|") + pair + "| [dB, " + unit(rq.output) + " per " + unit(rq.input) + "]";
  mag.logscale_x = true;
  ph.title = "phase";
  ph.xlabel = "frequency f [Hz]";
  ph.ylabel = "phase [deg]";
  ph.logscale_x = true;
  for (const FrequencyResponse& r : rs) {
    Series m{response_title(r, several), {}, {}, io::gnuplot_style(r.controller, "linespoints lw 2 pt 7 ps 0.6")};
    Series p = m;
    for (const FrequencyPoint& pt : r.points) {
      if (!pt.valid()) continue;
      m.x.push_back(pt.frequency_hz);
      m.y.push_back(pt.gain_db);
      p.x.push_back(pt.frequency_hz);
      p.y.push_back(pt.phase_deg);
    }
    mag.series.push_back(m);
    ph.series.push_back(p);
  }
  stage_figure(tx, {mag, ph}, sc.name + ": " + pair + " (stepped sine)",
               std::string("bode_") + name(rq.input) + "_" + name(rq.output));
}

// ---- margins -----------------------------------------------------------------

json margins_json(const Scenario& sc, const MarginsRequest& rq, const std::vector<ControllerMargins>& rs) {
  json j;
  j["provenance"] = provenance("eostab.margins", 2, &sc);  // 2: delay_margin -> delay_at_limit_cycle_s, pm_over_wc_s
  j["scenario"] = sc.name;
  j["source"] = sc.source;
  j["probe"] = {{"step_rad", rq.probe.step_rad},
                {"duration_s", rq.probe.duration_s},
                {"sustain_ratio", rq.probe.sustain_ratio},
                {"floor_fraction", rq.probe.floor_fraction},
                {"definition",
                 "unstable = diverged, or RMS2 >= sustain_ratio * RMS1 with RMS2 >= floor_fraction * |step| "
                 "(RMS of e - mean(e) over the middle and last thirds of the probe run)"}};
  j["search"] = {{"max_gain_factor", rq.max_gain_factor},
                 {"gain_tolerance", rq.gain_tolerance},
                 {"max_delay_s", rq.max_delay_s},
                 {"delay_resolution_s", sc.simulation.dt_s}};
  j["loop"] = {{"measured", rq.loop_sweep},
               {"injection_V", rq.injection_V},
               {"coherence_threshold", rq.coherence_threshold},
               {"definition", "L = -u_c/u_p, u_p = u_c + injection at the plant input"}};
  json ctrls = json::object();
  for (const ControllerMargins& m : rs) {
    json c;
    c["gain_margin"] = {
        {"status", name(m.gain.status)},
        {"factor", m.gain.status == SearchStatus::kFound ? json(m.gain.factor) : json(nullptr)},
        {"db", m.gain.status == SearchStatus::kFound ? json(20.0 * std::log10(m.gain.factor)) : json(nullptr)},
        {"stable_at", m.gain.lower},
        {"unstable_at", m.gain.status == SearchStatus::kBeyondMax ? json(nullptr) : json(m.gain.upper)},
        {"verdict_at_unstable", name(m.gain.verdict)},
        {"runs", m.gain.runs}};
    // The added delay at which the probe stops decaying (a limit cycle above the
    // floor, growth or divergence): not a linear delay margin (that is PM/ω_c below).
    const DelayAtLimitCycle& d = m.delay_at_limit_cycle;
    c["delay_at_limit_cycle_s"] = d.status == SearchStatus::kFound ? json(d.seconds) : json(nullptr);
    c["delay_at_limit_cycle_search"] = {
        {"status", name(d.status)},
        {"stable_at_s", d.lower_s},
        {"unstable_at_s", d.status == SearchStatus::kBeyondMax ? json(nullptr) : json(d.upper_s)},
        {"resolution_s", d.resolution_s},
        {"rms_threshold_rad", rq.probe.floor_fraction * std::fabs(rq.probe.step_rad)},
        {"sustain_ratio", rq.probe.sustain_ratio},
        {"verdict_at_unstable", name(d.verdict)},
        {"runs", d.runs}};
    json amp = json::array();
    for (const LimitCyclePoint& p : m.limit_cycle)
      amp.push_back({{"added_delay_s", p.added_delay_s},
                     {"rms_rad", p.verdict == Verdict::kDiverged ? json(nullptr) : json(p.rms_rad)},
                     {"verdict", name(p.verdict)}});
    c["limit_cycle_amplitude"] = amp;
    if (m.loop_measured) {
      const ClassicalMargins& k = m.classical;
      json pts = json::array();
      for (const FrequencyPoint& p : k.loop) pts.push_back(point_json(p));
      c["classical"] = {{"gain_margin_db", opt(k.gain_margin_db)},
                        {"gain_margin_factor", opt(k.gain_margin_factor)},
                        {"phase_crossover_hz", opt(k.phase_crossover_hz)},
                        {"lower_gain_margin_factor", opt(k.lower_gain_margin_factor)},
                        {"lower_phase_crossover_hz", opt(k.lower_phase_crossover_hz)},
                        {"phase_margin_deg", opt(k.phase_margin_deg)},
                        {"gain_crossover_hz", opt(k.gain_crossover_hz)},
                        {"pm_over_wc_s", opt(k.pm_over_wc_s)},
                        {"notes", k.notes},
                        {"loop", pts}};
    }
    ctrls[m.controller] = c;
  }
  j["controllers"] = ctrls;
  return j;
}

std::string margins_table(const Scenario& sc, const MarginsRequest& rq, const std::vector<ControllerMargins>& rs) {
  std::vector<std::vector<std::string>> rows;
  const std::vector<std::string> head{"controller",      "gain margin [x b]",         "[dB]",
                                      "delay at limit cycle [ms]", "GM (loop) [dB]", "at [Hz]",
                                      "PM (loop) [deg]", "at [Hz]",                   "PM/wc [ms]"};
  const auto o = [](const std::optional<double>& v, int d) { return v ? g(*v, d) : std::string("-"); };
  for (const ControllerMargins& m : rs) {
    std::string gm, gmdb, dm;
    switch (m.gain.status) {
      case SearchStatus::kFound:
        gm = g(m.gain.factor, 5);
        gmdb = g(20.0 * std::log10(m.gain.factor), 4);
        break;
      case SearchStatus::kBeyondMax:
        gm = "> " + g(m.gain.lower, 4);
        gmdb = "> " + g(20.0 * std::log10(m.gain.lower), 4);
        break;
      case SearchStatus::kUnstableNominal:
        gm = "unstable";
        gmdb = "-";
        break;
    }
    switch (m.delay_at_limit_cycle.status) {
      case SearchStatus::kFound: dm = g(1e3 * m.delay_at_limit_cycle.seconds, 5); break;
      case SearchStatus::kBeyondMax: dm = "> " + g(1e3 * m.delay_at_limit_cycle.lower_s, 4); break;
      case SearchStatus::kUnstableNominal: dm = "unstable"; break;
    }
    const ClassicalMargins& k = m.classical;
    const auto ms = [](const std::optional<double>& v) { return v ? std::optional<double>(1e3 * *v) : std::nullopt; };
    rows.push_back({m.controller, gm, gmdb, dm, o(k.gain_margin_db, 4), o(k.phase_crossover_hz, 4),
                    o(k.phase_margin_deg, 4), o(k.gain_crossover_hz, 4), o(ms(k.pm_over_wc_s), 4)});
  }
  // the controller's name left, the numbers right (io::render_table: aligned by display width)
  std::vector<io::Align> align(head.size(), io::Align::kRight);
  align.front() = io::Align::kLeft;
  std::string out =
      "scenario " + sc.name + ": margins of the loop as simulated (its friction, sensors, delay, amplifier)\n";
  out += "gain margin: factor on the plant gain b (Ku scaled) at which a " + g(rq.probe.step_rad, 3) +
         " rad step probe diverges or does not decay (RMS of e over the last third >= " + g(rq.probe.sustain_ratio, 3) +
         " x the middle third, above " + g(rq.probe.floor_fraction, 3) + " x the step), bisected to " +
         g(100.0 * rq.gain_tolerance, 3) + " %\n";
  out += "delay at limit cycle: added command delay at which it does (for a switching law: its chattering's limit "
         "cycle above RMS " + g(rq.probe.floor_fraction * std::fabs(rq.probe.step_rad), 3) + " rad), bisected to dt = " +
         g(1e3 * sc.simulation.dt_s, 4) + " ms (midpoint of the bracket); not a linear delay margin\n";
  if (rq.loop_sweep)
    out += "GM/PM (loop): from the stepped sine of L = -u_c/u_p (" + g(rq.injection_V, 3) +
           " V injected at the plant input) where the coherence is >= " + g(rq.coherence_threshold, 3) +
           "; PM/wc: the delay that would close that phase margin if the loop were linear\n";
  out += "\n" + io::render_table(head, rows, align);
  for (const ControllerMargins& m : rs)
    for (const std::string& n : m.classical.notes) out += m.controller + ": " + n + "\n";
  if (!rq.amplitude_delays_s.empty() && !rs.empty()) {
    // A switching law has no sharp boundary: its limit cycle grows with the delay.
    out += "\nlimit-cycle amplitude: RMS of e - mean(e) over the probe's last third [rad] against the added delay "
           "(threshold " + g(rq.probe.floor_fraction * std::fabs(rq.probe.step_rad), 3) + " rad; * = not stable)\n";
    std::vector<std::string> h{"controller"};
    for (const LimitCyclePoint& p : rs.front().limit_cycle) h.push_back(g(1e3 * p.added_delay_s, 4) + " ms");
    std::vector<std::vector<std::string>> body;
    for (const ControllerMargins& m : rs) {
      std::vector<std::string> r{m.controller};
      for (const LimitCyclePoint& p : m.limit_cycle)
        r.push_back(p.verdict == Verdict::kDiverged ? std::string("diverged")
                                                    : g(p.rms_rad, 3) + (unstable(p.verdict) ? "*" : ""));
      body.push_back(r);
    }
    std::vector<io::Align> right(h.size(), io::Align::kRight);
    right.front() = io::Align::kLeft;
    out += io::render_table(h, body, right);
  }
  return out;
}

void write_margins_outputs(io::OutputTransaction& tx, const Scenario& sc, const MarginsRequest& rq,
                           const std::vector<ControllerMargins>& rs, bool figures) {
  for (const ControllerMargins& m : rs)
    if (m.loop_measured)
      write_csv_with_provenance(tx, m.controller + ".loop.csv", frf_csv(m.classical.loop),
                                provenance(kFrfPointsFormat, kFrfPointsFormatVersion, &sc));
  tx.write_file("margins.json", margins_json(sc, rq, rs).dump(2) + "\n");
  if (!figures || !rq.loop_sweep) return;
  Figure mag, ph;
  mag.title = "gain |L|";
  mag.xlabel = "frequency f [Hz]";
  mag.ylabel = "|L| [dB]";
  mag.logscale_x = true;
  ph.title = "phase arg L";
  ph.xlabel = "frequency f [Hz]";
  ph.ylabel = "phase [deg]";
  ph.logscale_x = true;
  for (const ControllerMargins& m : rs) {
    Series a{m.controller, {}, {}, io::gnuplot_style(m.controller, "linespoints lw 2 pt 7 ps 0.6")};
    Series b = a;
    for (const FrequencyPoint& p : m.classical.loop) {
      a.x.push_back(p.frequency_hz);
      a.y.push_back(p.gain_db);
      b.x.push_back(p.frequency_hz);
      b.y.push_back(p.phase_deg);
    }
    mag.series.push_back(a);
    ph.series.push_back(b);
  }
  stage_figure(tx, {mag, ph}, sc.name + ": loop broken at the plant input, L = -u_c/u_p", "bode_loop");
}

// ---- jitter --------------------------------------------------------------------

json jitter_json(const Scenario& sc, const JitterReport& r) {
  json j;
  j["provenance"] = provenance("eostab.jitter", 1, &sc);
  j["scenario"] = sc.name;
  j["source"] = sc.source;
  j["window_s"] = r.window_s;
  j["trace_sample_period_s"] = r.sample_period_s;
  j["definition"] =
      "LOS error e = theta - theta_d (inertial pitch pointing error) over the last window_s; rms and peak of e - "
      "mean(e), "
      "mean = pointing bias; PSD by Welch (Hann, 50 % overlap, one-sided density); "
      "variance_share_below_first_bin = mean square of the Welch segments' means about mean(e) / variance of e "
      "(docs/jitter.md eq. J1): the part the PSD's lowest bin, welch_first_bin_hz = 1/(segment T), cannot resolve";
  json c = json::object();
  for (const ControllerJitter& x : r.controllers) {
    json e;
    e["diverged"] = x.diverged;
    e["message"] = x.message;
    if (!x.diverged) {
      e["los_rms_urad"] = x.rms_urad;
      e["los_peak_urad"] = x.peak_urad;
      e["los_mean_urad"] = x.mean_urad;
      e["welch_segment"] = x.psd.segment;
      e["welch_segments"] = x.psd.segments;
      e["welch_first_bin_hz"] = x.psd.frequency_hz.size() > 1 ? x.psd.frequency_hz[1] : 0.0;
      e["variance_share_below_first_bin"] = x.variance_share_below_first_bin;
      e["psd_rms_urad"] = x.cumulative_rms_urad.empty() ? 0.0 : x.cumulative_rms_urad.back();
      e["file"] = x.controller + ".los_psd.csv";
    }
    c[x.controller] = e;
  }
  j["controllers"] = c;
  if (r.base.available) {
    json bands = json::array();
    for (const OctaveBand& b : r.base.bands)
      bands.push_back({{"f_lo_hz", b.f_lo_hz},
                       {"f_hi_hz", b.f_hi_hz},
                       {"profile_mean", b.profile_mean},
                       {"synthesized_mean", b.synthesized_mean},
                       {"error_db", b.error_db}});
    j["base_motion"] = {{"profile_rms_rad_s", r.base.profile_rms_rad_s},
                        {"synthesized_rms_rad_s", r.base.synthesized_rms_rad_s},
                        {"sample_period_s", r.base.sample_period_s},
                        {"octave_bands", bands},
                        {"file", "base_psd.csv"}};
  }
  return j;
}

std::string jitter_table(const Scenario& sc, const JitterReport& r) {
  std::string out = "scenario " + sc.name + ": LOS jitter over the last " + g(r.window_s, 4) +
                    " s (e = theta - theta_d, mean removed; trace at " + g(r.sample_period_s, 4) + " s)\n";
  if (r.base.available)
    out += "base rate: profile RMS " + g(r.base.profile_rms_rad_s, 4) + " rad/s, synthesised " +
           g(r.base.synthesized_rms_rad_s, 4) + " rad/s over the run\n";
  for (const ControllerJitter& x : r.controllers)
    if (!x.diverged && x.psd.frequency_hz.size() > 1) {
      out += "Welch segment " + std::to_string(x.psd.segment) + " samples (" +
             g(static_cast<double>(x.psd.segment) * r.sample_period_s, 4) + " s, first bin " +
             g(x.psd.frequency_hz[1], 4) + " Hz, " + std::to_string(x.psd.segments) +
             " segments); below bin 1: the share of the variance in the segments' means (eq. J1), which the PSD "
             "cannot resolve (longer: --segment-s)\n";
      break;
    }
  std::vector<std::vector<std::string>> rows;
  std::string diverged;
  for (const ControllerJitter& x : r.controllers) {
    if (x.diverged) {
      diverged += x.controller + ": DIVERGED: " + x.message + "\n";
      continue;
    }
    rows.push_back({x.controller, g(x.rms_urad, 4), g(x.peak_urad, 4), g(x.mean_urad, 4),
                    g(x.cumulative_rms_urad.empty() ? 0.0 : x.cumulative_rms_urad.back(), 4),
                    g(100.0 * x.variance_share_below_first_bin, 3)});
  }
  const std::vector<std::string> head{"controller",     "LOS RMS [urad]", "LOS peak [urad]",
                                      "bias [urad]",    "PSD RMS [urad]", "below bin 1 [%]"};
  std::vector<io::Align> align(head.size(), io::Align::kRight);
  align.front() = io::Align::kLeft;
  out += "\n" + io::render_table(head, rows, align) + diverged;
  return out;
}

void write_jitter_outputs(io::OutputTransaction& tx, const Scenario& sc, const JitterReport& r, bool figures) {
  for (const ControllerJitter& x : r.controllers) {
    if (x.diverged) continue;
    std::string csv = "frequency_hz,psd_urad2_per_hz,cumulative_rms_urad\n";
    for (std::size_t k = 0; k < x.psd.frequency_hz.size(); ++k)
      csv +=
          g(x.psd.frequency_hz[k], 10) + "," + g(x.psd.density[k], 10) + "," + g(x.cumulative_rms_urad[k], 10) + "\n";
    write_csv_with_provenance(tx, x.controller + ".los_psd.csv", csv, provenance("eostab.los-psd", kPsdCsvFormatVersion, &sc));
  }
  if (r.base.available) {
    std::string csv = "frequency_hz,profile_psd_rad2_s2_per_hz,synthesized_psd_rad2_s2_per_hz\n";
    for (std::size_t k = 0; k < r.base.synthesized.frequency_hz.size(); ++k)
      csv += g(r.base.synthesized.frequency_hz[k], 10) + "," + g(r.base.profile_psd[k], 10) + "," +
             g(r.base.synthesized.density[k], 10) + "\n";
    write_csv_with_provenance(tx, "base_psd.csv", csv, provenance("eostab.base-psd", kPsdCsvFormatVersion, &sc));
  }
  tx.write_file("jitter.json", jitter_json(sc, r).dump(2) + "\n");
  if (!figures) return;
  Figure psd, cum;
  psd.title = sc.name + ": LOS jitter PSD (Welch)";
  psd.xlabel = "frequency f [Hz]";
  psd.ylabel = "PSD of e [µrad²/Hz]";
  psd.logscale_x = psd.logscale_y = true;
  cum.title = sc.name + ": cumulative LOS jitter RMS, sqrt(∫_0^f S df)";
  cum.xlabel = "frequency f [Hz]";
  cum.ylabel = "cumulative RMS [µrad]";
  cum.logscale_x = true;
  for (const ControllerJitter& x : r.controllers) {
    if (x.diverged) continue;
    psd.series.push_back({x.controller, x.psd.frequency_hz, x.psd.density, io::gnuplot_style(x.controller)});
    cum.series.push_back({x.controller, x.psd.frequency_hz, x.cumulative_rms_urad, io::gnuplot_style(x.controller)});
  }
  if (!psd.series.empty()) {
    stage_figure(tx, {psd}, psd.title, "los_psd");
    stage_figure(tx, {cum}, cum.title, "los_cumulative_rms");
  }
  if (r.base.available) {
    Figure b;
    b.title = sc.name + ": base-rate PSD, profile and synthesised (Welch)";
    b.xlabel = "frequency f [Hz]";
    b.ylabel = "PSD of ω_base [(rad/s)²/Hz]";
    b.logscale_x = b.logscale_y = true;
    // Up to a little past the profile's end: beyond it only the window's leakage floor remains.
    const double f_end = 1.25 * (sc.base_motion.psd ? sc.base_motion.psd->frequency_hz.back() : 0.0);
    Series syn{"synthesised", {}, {}, "lines lw 1"};
    Series pro{"profile", {}, {}, "lines lw 2 dt 2 lc rgb 'black'"};
    for (std::size_t k = 0; k < r.base.synthesized.frequency_hz.size(); ++k) {
      const double f = r.base.synthesized.frequency_hz[k];
      if (f > f_end) break;
      syn.x.push_back(f);
      syn.y.push_back(r.base.synthesized.density[k]);
      pro.x.push_back(f);
      pro.y.push_back(r.base.profile_psd[k]);
    }
    b.series.push_back(syn);
    b.series.push_back(pro);
    stage_figure(tx, {b}, b.title, "base_psd");
  }
}

}  // namespace eostab::freq

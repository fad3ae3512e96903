// eostab excite --out FILE.csv: a command sequence (PRBS or multisine) to play
// on the hardware for an identification experiment (docs/identify.md).
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "common.hpp"
#include "eostab/ident/excite.hpp"
#include "eostab/io/output.hpp"
#include "eostab/io/provenance.hpp"
#include "eostab/sim/scenario.hpp"

namespace eostab::cli {

namespace {

struct ExciteCmdOptions {
  std::string out;
  std::string signal{"prbs"};
  std::string band{"0.1:20"};
  ident::ExciteOptions e;
};

/// "LOW:HIGH" in Hz.
void parse_band(const std::string& text, ident::ExciteOptions& e) {
  const std::size_t colon = text.find(':');
  std::size_t used_lo = 0, used_hi = 0;
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no colon");
    const std::string lo = text.substr(0, colon), hi = text.substr(colon + 1);
    e.f_lo_hz = std::stod(lo, &used_lo);
    e.f_hi_hz = std::stod(hi, &used_hi);
    if (used_lo != lo.size() || used_hi != hi.size()) throw std::invalid_argument("trailing text");
  } catch (const std::exception&) {
    throw ScenarioError("--band", 0, 0, "", "expected LOW:HIGH in Hz, e.g. 0.1:20 (got \"" + text + "\")");
  }
}

int excite_command(ExciteCmdOptions& o) {
  io::FileOutput out(o.out);  // checked and locked before the work; "-" is standard output
  // FILE.provenance.json beside FILE.csv (none on standard output), checked as early.
  std::unique_ptr<io::FileOutput> sidecar;
  if (!out.to_stdout()) sidecar = std::make_unique<io::FileOutput>(provenance_sidecar_name(o.out));
  o.e.signal = o.signal == "multisine" ? ident::ExciteSignal::kMultisine : ident::ExciteSignal::kPrbs;
  parse_band(o.band, o.e);
  const ident::Excitation x = ident::make_excitation(o.e);  // checks every option first
  // "eostab.excitation" 2: the header first (1: the provenance as '#' lines before it).
  if (sidecar) sidecar->publish(provenance_sidecar(o.out, provenance("eostab.excitation", 2, ProvenanceInput{})));
  out.publish(ident::excitation_csv(x));
  // With the CSV on standard output, the report goes to standard error.
  FILE* report = out.to_stdout() ? stderr : stdout;
  if (x.prbs_order > 0) {
    std::fprintf(report, "PRBS of order %d (period 2^%d - 1 = %llu chips), clock %s Hz (hold %d samples), band %s .. %s Hz "
                "(-3 dB)\n",
                x.prbs_order, x.prbs_order, static_cast<unsigned long long>(signal::prbs_period(x.prbs_order)),
                general(o.e.sample_rate_hz / x.hold_samples, 6).c_str(), x.hold_samples,
                general(x.band_lo_hz, 4).c_str(), general(x.band_hi_hz, 4).c_str());
  } else {
    std::fprintf(report, "multisine of %zu lines, %s .. %s Hz, crest factor %s\n", x.tones.size(),
                general(x.band_lo_hz, 4).c_str(), general(x.band_hi_hz, 4).c_str(), general(x.crest_factor, 3).c_str());
  }
  std::fprintf(report, "%d period%s of %s s = %s s at %s Hz (%zu samples), |u - mean| <= %s V, RMS %s V -> %s\n", x.periods,
              x.periods == 1 ? "" : "s", general(x.period_s, 6).c_str(),
              general(x.period_s * x.periods, 6).c_str(), general(o.e.sample_rate_hz, 6).c_str(), x.u_V.size(),
              general(o.e.amplitude_V, 4).c_str(), general(x.rms_V, 4).c_str(),
              out.to_stdout() ? "standard output" : o.out.c_str());
  std::fflush(report);
  return kExitOk;
}

}  // namespace

Command add_excite_command(CLI::App& root) {
  auto o = std::make_shared<ExciteCmdOptions>();
  CLI::App* app = root.add_subcommand(
      "excite", "write an excitation command (PRBS or multisine, t_s,u_V) to play on the axis for `eostab identify`");
  app->add_option("-o,--out", o->out, "output CSV file (a regular file is replaced; - for standard output)")->required()->type_name("FILE");
  app->add_option("--signal", o->signal, "prbs (default) or multisine")
      ->check(CLI::IsMember({"prbs", "multisine"}))
      ->type_name("KIND");
  app->add_option("--amplitude", o->e.amplitude_V,
                  "PRBS level ±A, multisine peak [V] (default 0.5); keep it above the friction breakaway")
      ->type_name("V");
  app->add_option("--mean", o->e.mean_V, "constant level added [V] (default 0)")->type_name("V");
  app->add_option("--band", o->band, "band to excite LOW:HIGH [Hz] (default 0.1:20); cover the pole -a/2π and beyond")
      ->type_name("LOW:HIGH");
  app->add_option("--duration", o->e.duration_s, "total length [s] (default 60; PRBS: the whole periods that fit)")
      ->type_name("S");
  app->add_option("--sample-rate", o->e.sample_rate_hz, "samples per second, the rate the player and logger run at (default 1000)")
      ->type_name("HZ");
  app->add_option("--periods", o->e.periods, "repetitions of one period, for averaging noise (default 1)")
      ->type_name("N");
  app->add_option("--lines", o->e.lines, "multisine lines (default 30, fewer if the band holds fewer)")
      ->type_name("N");
  app->add_option("--seed", o->e.seed, "a circular shift of the period: same spectrum, another sequence (default 0)")
      ->type_name("N");
  app->add_option("--limit", o->e.limit_V, "refuse an amplitude with |mean| + A above this [V] (0 = no check)")
      ->type_name("V");
  app->footer(
      "Example:\n"
      "  eostab excite --out excite.csv --amplitude 0.5 --band 0.1:20 --duration 60 --sample-rate 1000\n"
      "Play the file open loop (the rate must not run away: see docs/identify.md), log t_s, the command and the\n"
      "gyro rate at the same rate, then `eostab identify LOG.csv --out DIR`.\n"
      "Exit status: 0 ok, 2 bad options (nothing is written).");
  return {app, [o] { return excite_command(*o); }};
}


}  // namespace eostab::cli

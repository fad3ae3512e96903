// [base_motion] of a scenario: the carrier's rate profile (sine, random, a
// CSV, a PSD), or in a two-axis scenario the body-rate file (gimbal_reader.cpp).
// Split out of scenario.cpp; read with the same Reader and key table.
#include <cmath>
#include <filesystem>

#include "eostab/io/input.hpp"
#include "scenario_internal.hpp"

namespace eostab::detail {

// [base_motion]: a fixed base unless set (docs/sweeps.md); in a two-axis
// scenario also the body-rate file (gimbal_reader.cpp).
void read_base_motion(const toml::table& root, const std::string& file, FileAccess files, Scenario& sc) {
  if (const toml::table* t = sub_table(root, "base_motion", file)) {
    const Reader r(*t, schema::section("base_motion"), "base_motion", file);
    BaseMotionSpec& b = sc.base_motion;
    const std::string prof = r.choice("profile");
    b.kind = prof == "sine"     ? BaseMotionKind::kSine
             : prof == "random" ? BaseMotionKind::kRandom
             : prof == "csv"    ? BaseMotionKind::kCsv
             : prof == "psd"    ? BaseMotionKind::kPsd
                                : BaseMotionKind::kNone;
    b.amplitude_rad_s = r.real("amplitude_rad_s");
    b.frequency_rad_s = r.real("frequency_rad_s");
    b.phase_rad = r.real("phase_rad");
    b.rms_rad_s = r.real("rms_rad_s");
    b.bandwidth_hz = r.real("bandwidth_hz");
    b.sample_period_s = r.real("sample_period_s");
    if (b.kind == BaseMotionKind::kCsv || b.kind == BaseMotionKind::kPsd) {
      const bool psd = b.kind == BaseMotionKind::kPsd;
      b.file = r.has("file") ? r.str("file") : "";
      if (b.file.empty())
        r.fail("profile", psd ? "profile = \"psd\" needs file = \"PATH\" (columns frequency_hz,psd_rad2_s2_per_hz)"
                              : "profile = \"csv\" needs file = \"PATH\" (columns t_s,rate_rad_s)");
      if (files == FileAccess::kDeny)
        r.fail("file", "this scenario may not open files (the page server never reads a path sent to it); run it "
                       "with `eostab run` (got \"" + b.file + "\")");
      std::filesystem::path path(b.file);
      if (path.is_relative() && file != "<string>") path = std::filesystem::path(file).parent_path() / path;
      std::string text;
      try {
        text = io::read_input(path.string(), io::kBaseRateCsv);
      } catch (const InputError& e) {
        r.fail("file", std::string(psd ? "the PSD profile " : "the base-rate profile ") + std::string(e.what()));
      }
      sc.input_files.push_back(path.string());
      try {
        if (psd) b.psd = std::make_shared<const PsdProfile>(parse_psd_profile_csv(text, path.string()));
        else if (body_rate_header(text)) read_body_rates(r, text, path.string(), sc);
        else b.profile = std::make_shared<const BaseProfile>(parse_base_profile_csv(text, path.string()));
      } catch (const std::runtime_error& e) {
        r.fail("file", e.what());
      }
      if (psd) {
        const double nyq = 0.5 / b.sample_period_s;
        if (!(b.psd->highest_nonzero_hz() < nyq))
          r.fail("sample_period_s", "the PSD profile reaches " + number_text(b.psd->highest_nonzero_hz()) +
                                        " Hz, at or above the synthesis Nyquist rate 1/(2 sample_period_s) = " + number_text(nyq) +
                                        " Hz (expected a smaller sample_period_s; got " + number_text(b.sample_period_s) + ")");
        const double samples = std::ceil(sc.duration_s / b.sample_period_s) + 2.0;
        if (!(samples <= static_cast<double>(kMaxPsdSamples)))
          r.fail("sample_period_s", "expected at most 2^23 synthesised samples in duration_s (got " + number_text(samples) + ")");
      }
    }
  }
}

}  // namespace eostab::detail

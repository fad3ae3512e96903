// libFuzzer target for the sweep-file loader (eostab::sweep::load_sweep_string).
//
// Input: a sweep file, loaded as if it were fuzz/sweep-base/sweep.toml, so that
// `scenario = "base.toml"` names the short scenario shipped beside it (any
// other path goes through the input door like a user's would).
//
// The property, checked on every input:
//  1. the loader never crashes, hangs or trips ASan/UBSan, and throws nothing
//     but SweepError or ScenarioError (the latter located at a file or a --set);
//  2. an accepted sweep has 1 to kMaxSweepRuns runs (a grid's product of its
//     value counts, computed here independently), distinct varied keys, a
//     16-digit hash, its base scenario's controllers, and bounds in order;
//  3. the first and the last run sample one value per [[vary]] without
//     crashing, within the bounds of a bounded distribution.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>

#include "eostab/analysis/sweep.hpp"
#include "eostab/io/limits.hpp"
#include "eostab/sim/scenario.hpp"

namespace {

[[noreturn]] void violated(const char* what, const std::string& detail = "") {
  std::fprintf(stderr, "fuzz_sweep: accepted sweep violates: %s %s\n", what, detail.c_str());
  std::abort();
}

#define REQUIRE(cond, detail)               \
  do {                                      \
    if (!(cond)) violated(#cond, (detail)); \
  } while (0)

const std::string kSource = EOSTAB_SOURCE_DIR "/fuzz/sweep-base/sweep.toml";

void check(const eostab::sweep::SweepSpec& s) {
  using eostab::sweep::Distribution;
  REQUIRE(s.runs >= 1 && s.runs <= eostab::io::kMaxSweepRuns, std::to_string(s.runs));
  if (s.mode == eostab::sweep::Mode::kGrid) {
    std::uint64_t product = 1;
    for (const auto& v : s.vary) {
      const auto next = eostab::io::checked_mul(product, v.values.size());
      REQUIRE(next.has_value(), "the grid's run count overflows");
      product = *next;
    }
    REQUIRE(product == s.runs, std::to_string(s.runs));
  }
  std::set<std::string> keys;
  for (const auto& v : s.vary) {
    REQUIRE(keys.insert(v.key).second, v.key);
    if (v.distribution == Distribution::kValues) REQUIRE(!v.values.empty(), v.key);
    if (v.bounded) REQUIRE(v.min <= v.max, v.key);
  }
  REQUIRE(s.hash.size() == 16 && s.hash.find_first_not_of("0123456789abcdef") == std::string::npos, s.hash);
  REQUIRE(!s.controllers.empty(), s.name);
  REQUIRE(eostab::name_problem(s.name, true).empty(), s.name);
  for (const std::uint64_t i : {std::uint64_t{0}, s.runs - 1}) {
    const auto sample = eostab::sweep::sample_run(s, i);
    REQUIRE(sample.size() == s.vary.size(), std::to_string(i));
    for (std::size_t k = 0; k < sample.size(); ++k) {
      const auto& v = s.vary[k];
      REQUIRE(sample[k].first == v.key, v.key);
      if (v.distribution != Distribution::kValues && v.bounded) {
        const double x = std::strtod(sample[k].second.c_str(), nullptr);
        REQUIRE(x >= v.min && x <= v.max, sample[k].second);
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  eostab::sweep::SweepSpec spec;
  try {
    spec = eostab::sweep::load_sweep_string(text, kSource);
  } catch (const eostab::sweep::SweepError&) {
    return 0;
  } catch (const eostab::ScenarioError& e) {
    REQUIRE(!e.file().empty() && std::string(e.what()).rfind(e.file(), 0) == 0, e.what());
    return 0;
  }
  // Any other exception escapes: libFuzzer reports it.
  check(spec);
  return 0;
}

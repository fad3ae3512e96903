// One source for every parameter: each key is declared once, beside its
// struct member (describe() in include/eostab/core/), and every other copy is
// derived from that declaration. These tests pin each derived copy against it:
//  * the key table (defaults, ranges, units, labels) == the declarations and
//    the members' initialisers;
//  * include/eostab/eostab_ctrl.h, read as text, field by field == the
//    declarations (name, type, order), and the C conversion moves every field
//    exactly once, both ways;
//  * tuned_params.h's initialiser names every field;
//  * `eostab list --format json` is the table;
//  * the registry lists the types everywhere;
//  * the default that had drifted (k: 1 in the struct, 2 in the table) is one value.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_harness.hpp"
#include "eostab/core/controller.hpp"
#include "eostab/core/ctrl_c.hpp"
#include "eostab/io/schema.hpp"
#include "eostab/sim/ctrl_c_source.hpp"
#include "eostab/sim/scenario.hpp"

namespace {

namespace core = eostab::core;
namespace schema = eostab::schema;

/// Every key a visitor sees, with its member's value, group and kind.
struct Row {
  std::string group, member, key, type;
  double value;
  std::string choice;  ///< the current name, for choices
};

struct Collect {
  std::vector<Row> rows;
  std::string group_name;
  template <class U>
  void number(U& v, const char* m, const core::Key& k) {
    rows.push_back({group_name, m, k.key, "float", static_cast<double>(v), ""});
  }
  void odd(int& v, const char* m, const core::Key& k) { rows.push_back({group_name, m, k.key, "int", double(v), ""}); }
  void flag(bool& v, const char* m, const core::Key& k) {
    rows.push_back({group_name, m, k.key, "int", v ? 1.0 : 0.0, ""});
  }
  template <class E, unsigned N>
  void choice(E& v, const char* m, const core::Key& k, const core::Choice<E> (&c)[N]) {
    const char* name = core::choice_name(c, v);
    rows.push_back({group_name, m, k.key, "int", double(static_cast<int>(v)), name ? name : "?"});
  }
  void group(const char* g) { group_name = g; }
  void end_group() { group_name.clear(); }
};

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Params, TheKeyTableIsTheDeclarationsAndTheInitialisers) {
  std::size_t checked = 0;
  for (const core::LawInfo& law : core::kLaws) {
    core::ControllerParams<double> defaults{};
    defaults.kind = law.kind;
    Collect c;
    core::describe(c, defaults, law.kind);
    const schema::Section& sec = schema::section(std::string("controller.") + law.name);
    EXPECT_EQ(sec.description, law.description);
    // The table's rows are: type, name, then exactly the declarations, in order.
    ASSERT_GE(sec.params.size(), c.rows.size() + 2) << law.name;
    EXPECT_EQ(sec.params[0].key, "type");
    EXPECT_EQ(sec.params[1].key, "name");
    for (std::size_t i = 0; i < c.rows.size(); ++i) {
      const Row& r = c.rows[i];
      const schema::Param& p = sec.params[i + 2];
      EXPECT_EQ(p.key, r.key) << law.name;
      EXPECT_EQ(p.member, r.member) << law.name << "." << r.key;
      EXPECT_EQ(p.group, r.group) << law.name << "." << r.key;
      if (p.type == schema::Type::kChoice) {
        EXPECT_EQ(p.default_text, r.choice) << law.name << "." << r.key;
      } else {
        // The default is the member's initialiser: one value.
        EXPECT_EQ(p.default_value, r.value) << law.name << "." << r.key;
      }
      ++checked;
    }
  }
  EXPECT_GE(checked, 50u);  // every key of every law (55 before the ADRC)
}

TEST(Params, TheDriftedDefaultIsOneValue) {
  // k was 1 in NftsmcParams and 2.0 in the table: a C-API user got k = 1 and a
  // scenario user k = 2. docs/reproduction.md chooses k = 1 (the paper's
  // reproduction, open item 1), and every copy now reads it from the member.
  EXPECT_EQ(core::NftsmcParams<double>{}.k_per_s, 1.0);
  const schema::Param* k = schema::find(schema::section("controller.i-nftsmc"), "k");
  ASSERT_NE(k, nullptr);
  EXPECT_EQ(k->default_value, 1.0);
  EXPECT_EQ(k->default_text, "1");
  eostab_ctrl_params p;
  ASSERT_EQ(eostab_ctrl_default_params(&p, EOSTAB_CTRL_I_NFTSMC), EOSTAB_CTRL_OK);
  EXPECT_EQ(p.nftsmc.k_per_s, 1.0f);
  const eostab::Scenario sc = eostab::load_scenario_string(
      "name = \"k\"\nduration_s = 0.01\n[[controller]]\ntype = \"i-nftsmc\"\n", "<test>");
  EXPECT_EQ(sc.controllers[0].params.nftsmc.k_per_s, 1.0);
}

TEST(Params, RangesAndTuningRangesAreTheDeclarations) {
  const schema::Section& i = schema::section("controller.i-nftsmc");
  const schema::Param* F = schema::find(i, "F");
  ASSERT_NE(F, nullptr);
  EXPECT_EQ(F->unit, "rad/s²");
  EXPECT_EQ(F->symbol, "F");
  EXPECT_EQ(F->label, "initial switching gain");
  EXPECT_EQ(F->min, 0.0);
  EXPECT_FALSE(F->min_open);
  EXPECT_TRUE(std::isinf(F->max));
  EXPECT_EQ(F->tune_low, 0.0);
  EXPECT_EQ(F->tune_high, 20.0);
  EXPECT_TRUE(F->tuned);
  EXPECT_FALSE(F->log_scale);
  const schema::Param* phi = schema::find(schema::section("controller.smc"), "boundary_layer");
  ASSERT_NE(phi, nullptr);
  EXPECT_EQ(phi->applies_when, "switching=saturation,tanh");
  EXPECT_TRUE(phi->min_open);
  // applies(): the key matters only when the choice has one of the values.
  EXPECT_FALSE(schema::applies(*phi, [](const std::string& key) { return key == "switching" ? "sign" : ""; }));
  EXPECT_TRUE(schema::applies(*phi, [](const std::string& key) { return key == "switching" ? "tanh" : ""; }));
  // The odd integers carry their bound.
  const schema::Param* g = schema::find(i, "g");
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->type, schema::Type::kOddInteger);
  EXPECT_EQ(g->max, 1000001.0);
}

/// The fields of include/eostab/eostab_ctrl.h's struct `name`, as (type, field).
std::vector<std::pair<std::string, std::string>> c_fields(const std::string& header, const std::string& name) {
  const std::string open = "typedef struct " + name + " {";
  const std::size_t a = header.find(open);
  EXPECT_NE(a, std::string::npos) << name;
  if (a == std::string::npos) return {};
  const std::size_t b = header.find("} " + name + ";", a);
  std::string body = header.substr(a + open.size(), b - a - open.size());
  body = std::regex_replace(body, std::regex(R"(/\*[^*]*\*+(?:[^/*][^*]*\*+)*/)"), " ");  // comments
  std::vector<std::pair<std::string, std::string>> out;
  std::stringstream decls(body);
  std::string decl;
  while (std::getline(decls, decl, ';')) {
    std::stringstream words(decl);
    std::string type, rest, piece;
    if (!(words >> type)) continue;
    std::getline(words, rest);
    std::stringstream names(rest);
    while (std::getline(names, piece, ',')) {
      piece.erase(0, piece.find_first_not_of(" \t\n"));
      piece.erase(piece.find_last_not_of(" \t\n") + 1);
      if (!piece.empty()) out.emplace_back(type, piece);
    }
  }
  return out;
}

TEST(Params, TheCHeaderIsTheDeclarationsFieldByField) {
  const std::string header = read_text(std::string(EOSTAB_SOURCE_DIR) + "/include/eostab/eostab_ctrl.h");
  ASSERT_FALSE(header.empty());
  core::ControllerParams<float> p{};
  Collect c;
  core::describe_all(c, p);
  // The head, then one sub-struct per group of describe_all(), in its order.
  std::vector<std::string> groups;
  for (const Row& r : c.rows)
    if (groups.empty() || groups.back() != r.group) groups.push_back(r.group);
  std::vector<std::pair<std::string, std::string>> head{{"int", "kind"},
                                                        {"float", "control_period_s"},
                                                        {"float", "output_limit_V"},
                                                        {"float", "model_a_per_s"},
                                                        {"float", "model_b_rad_s2_per_V"},
                                                        {"int", "use_observer"}};
  for (const std::string& g : groups) head.emplace_back("eostab_ctrl_" + g + "_params", g);
  EXPECT_EQ(c_fields(header, "eostab_ctrl_params"), head);
  std::size_t fields = 0;
  for (const std::string& g : groups) {
    std::vector<std::pair<std::string, std::string>> want;
    for (const Row& r : c.rows)
      if (r.group == g) want.emplace_back(r.type, r.member);
    EXPECT_EQ(c_fields(header, "eostab_ctrl_" + g + "_params"), want) << g;
    fields += want.size();
  }
  EXPECT_EQ(fields, core::detail::c_law_fields());
  // The kinds of the C enum are the registry's names.
  for (const core::LawInfo& law : core::kLaws) {
    if (!law.core) continue;
    std::string macro = "EOSTAB_CTRL_";
    for (const char* q = law.name; *q != '\0'; ++q)
      macro += *q == '-' ? '_' : static_cast<char>(std::toupper(static_cast<unsigned char>(*q)));
    EXPECT_NE(header.find(macro + " = " + std::to_string(static_cast<int>(law.kind))), std::string::npos) << macro;
  }
}

/// Gives every key of describe_all() a value of its own.
struct Distinct {
  int n{0};
  template <class U>
  void number(U& v, const char*, const core::Key&) {
    v = static_cast<U>(1.25 * ++n);
  }
  void odd(int& v, const char*, const core::Key&) { v = 2 * ++n + 1; }
  void flag(bool& v, const char*, const core::Key&) { v = (++n % 2) == 0; }
  template <class E, unsigned N>
  void choice(E& v, const char*, const core::Key&, const core::Choice<E> (&c)[N]) {
    v = c[static_cast<unsigned>(++n) % N].value;
  }
  void group(const char*) {}
  void end_group() {}
};

TEST(Params, TheCConversionMovesEveryFieldOnceBothWays) {
  core::ControllerParams<float> p{};
  p.kind = core::ControllerKind::kSmc;
  p.model = {-2.5f, 7.0f};
  p.use_observer = false;
  p.output_limit_V = 3.5f;
  Distinct d;
  core::describe_all(d, p);
  const eostab_ctrl_params c = core::to_c(p, 0.002f);
  EXPECT_EQ(c.kind, EOSTAB_CTRL_SMC);
  EXPECT_EQ(c.control_period_s, 0.002f);
  EXPECT_EQ(c.output_limit_V, 3.5f);
  EXPECT_EQ(c.use_observer, 0);
  // Named fields hold the values the walk gave them, in the header's order.
  Collect want;
  core::describe_all(want, p);
  EXPECT_EQ(static_cast<double>(c.observer.gain_per_s), want.rows.front().value);
  EXPECT_EQ(static_cast<double>(c.adrc.reference_feedforward), want.rows.back().value);
  for (const Row& r : want.rows) {
    if (r.group == "nftsmc" && r.member == "k_per_s") {
      EXPECT_EQ(static_cast<double>(c.nftsmc.k_per_s), r.value);
    } else if (r.group == "smc" && r.member == "switching") {
      EXPECT_EQ(static_cast<double>(c.smc.switching), r.value);
    } else if (r.group == "pid" && r.member == "rate_kd") {
      EXPECT_EQ(static_cast<double>(c.pid.rate_kd), r.value);
    } else if (r.group == "adrc" && r.member == "omega_o_rad_s") {
      EXPECT_EQ(static_cast<double>(c.adrc.omega_o_rad_s), r.value);
    }
  }
  // And back: the same value in every member.
  const core::ControllerParams<float> back = core::to_core<float>(c);
  Collect got;
  core::ControllerParams<float> b = back;
  core::describe_all(got, b);
  ASSERT_EQ(got.rows.size(), want.rows.size());
  for (std::size_t i = 0; i < want.rows.size(); ++i)
    EXPECT_EQ(got.rows[i].value, want.rows[i].value) << want.rows[i].group << "." << want.rows[i].member;
  EXPECT_EQ(back.kind, p.kind);
  EXPECT_EQ(back.output_limit_V, p.output_limit_V);
  // The cast between scalars moves every key too.
  const core::ControllerParams<double> wide = core::cast_params<double>(p);
  Collect w;
  core::ControllerParams<double> wd = wide;
  core::describe_all(w, wd);
  for (std::size_t i = 0; i < want.rows.size(); ++i) EXPECT_EQ(w.rows[i].value, want.rows[i].value);
}

TEST(Params, TheCInitialiserNamesEveryField) {
  core::ControllerParams<float> p{};
  p.kind = core::ControllerKind::kAdrc;
  const std::string text = eostab::c_initializer(core::to_c(p, 0.001f), eostab::CFloatStyle::kDecimal, "  ");
  EXPECT_NE(text.find(".kind = EOSTAB_CTRL_ADRC"), std::string::npos) << text;
  Collect c;
  core::describe_all(c, p);
  for (const Row& r : c.rows) {
    EXPECT_NE(text.find("." + r.group + " = {"), std::string::npos) << r.group;
    EXPECT_NE(text.find("." + r.member + " = "), std::string::npos) << r.member;
  }
  EXPECT_NE(text.find(".switching = 0 /* sign */"), std::string::npos) << text;
  EXPECT_NE(text.find(".omega_c_rad_s = 5.0f"), std::string::npos) << text;
}

TEST(Params, ListFormatJsonIsTheTable) {
  const eostab::testing::TempDir dir;
  const auto r = eostab::testing::run_cli(dir.path(), {"list", "--format", "json"});
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "eostab.keys");
  EXPECT_EQ(j, schema::table_json());
  bool found = false;
  for (const auto& s : j["sections"]) {
    if (s["path"] != "controller.adrc") continue;
    for (const auto& p : s["params"]) {
      if (p["key"] != "omega_o") continue;
      found = true;
      EXPECT_EQ(p["unit"], "rad/s");
      EXPECT_EQ(p["symbol"], "ω_o");
      EXPECT_EQ(p["member"], "omega_o_rad_s");
      EXPECT_EQ(p["group"], "adrc");
      EXPECT_EQ(p["default"], "25");
      EXPECT_EQ(p["scale"], "log");
      EXPECT_EQ(p["tune"]["low"], 2.0);
      EXPECT_EQ(p["tune"]["high"], 500.0);
    }
  }
  EXPECT_TRUE(found);
  const auto bad = eostab::testing::run_cli(dir.path(), {"list", "--format", "yaml"});
  EXPECT_EQ(bad.status, 2);
  EXPECT_EQ(bad.err, "eostab: --format: expected text, markdown or json (got \"yaml\")\n");
}

TEST(Params, TheRegistryListsTheTypes) {
  std::vector<std::string> names;
  for (const core::LawInfo& law : core::kLaws) names.emplace_back(law.name);
  EXPECT_EQ(schema::types_of("controller"), names);
  EXPECT_EQ(names, (std::vector<std::string>{"i-nftsmc", "nftsmc-fixed", "smc", "pid", "adrc", "replay"}));
  // replay has its own kind, and the core refuses to run it.
  EXPECT_EQ(core::find_law("replay")->kind, core::ControllerKind::kReplay);
  core::ControllerParams<double> p{};
  p.kind = core::ControllerKind::kReplay;
  EXPECT_EQ(core::check(p).error, core::ParamError::kKind);
  // Every kind's row is found by its name and its kind.
  for (const core::LawInfo& law : core::kLaws) {
    EXPECT_EQ(core::find_law(law.name), &law);
    EXPECT_EQ(&core::law_info(law.kind), &law);
  }
}

TEST(Params, ErrorsNameTheKeyWithoutATableOfTheirOwn) {
  // The reader's error locations come from the declarations (there is no
  // key_of table to keep in step): a constraint between keys is blamed on the
  // key that was set.
  const std::string base = "name = \"e\"\nduration_s = 0.01\n[[controller]]\ntype = \"i-nftsmc\"\n";
  try {
    (void)eostab::load_scenario_string(base, "e.toml", {"controller.i-nftsmc.q=3"});
    FAIL();
  } catch (const eostab::ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()),
              "--set controller.i-nftsmc.q=3: controller.i-nftsmc.q: p/q must lie in (1, 2) (got p/q = 7/3)");
    EXPECT_EQ(e.key(), "controller.i-nftsmc.q");
  }
  try {
    (void)eostab::load_scenario_string(base + "g = 3\n", "e.toml");
    FAIL();
  } catch (const eostab::ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()),
              "e.toml:5:5: controller.i-nftsmc.g: g/h must be greater than p/q (got g/h = 3/3 <= p/q = 7/5)");
  }
}

}  // namespace

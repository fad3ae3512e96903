// The provenance block's CSV form read back (eostab/io/provenance.hpp): what
// eostab.read_trace returns as its provenance dict (docs/python.md).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "eostab/io/error.hpp"
#include "eostab/io/provenance.hpp"

namespace {

using nlohmann::json;

TEST(Provenance, CsvCommentsReadBackToTheSameBlock) {
  eostab::ProvenanceInput in;
  in.scenario = "step";
  in.scenario_source = "scenarios/step.toml";
  in.scenario_hash = "fnv1a64:3541e4efc2fe6564";
  in.set = {"plant.inertia_kg_m2=0.7", "controller.i-nftsmc.k=2.5"};
  const json block = eostab::provenance("eostab.trace", 2, in);
  const std::string text = eostab::provenance_csv_comments(block) + "t_s,theta_rad\n0,0\n# not a comment line\n";
  EXPECT_EQ(eostab::provenance_from_csv_comments(text), block);
  // format_version an integer, git_dirty a boolean, set the two lines in their order
  const json back = eostab::provenance_from_csv_comments(text);
  EXPECT_EQ(back.at("format_version"), 2);
  EXPECT_TRUE(back.at("git_dirty").is_boolean());
  EXPECT_EQ(back.at("set"), json::array({"plant.inertia_kg_m2=0.7", "controller.i-nftsmc.k=2.5"}));
}

TEST(Provenance, NullsNoOverridesAndOtherKeys) {
  // A block with no scenario (metrics of a log) and no --set: nulls, and "set" is [].
  const json block = eostab::provenance("eostab.log-metrics", 1, {});
  ASSERT_TRUE(block.at("scenario").is_null());
  EXPECT_EQ(eostab::provenance_from_csv_comments(eostab::provenance_csv_comments(block)), block);
  // Keys outside the table: JSON literals when they read as one, else strings; free comments skipped.
  const json other = eostab::provenance_from_csv_comments(
      "# runs: 16\r\n# ratio: 0.5\n# flag: true\n# name: 0.2.0\n# empty:\n# a free comment\n#\nrun,seed\n");
  EXPECT_EQ(other, json({{"runs", 16}, {"ratio", 0.5}, {"flag", true}, {"name", "0.2.0"}, {"empty", ""},
                         {"set", json::array()}}));
  EXPECT_EQ(eostab::provenance_from_csv_comments("t_s,theta_rad\n0,0\n"), json::object());
  EXPECT_EQ(eostab::provenance_from_csv_comments(""), json::object());
}

TEST(Provenance, TheFileBesideACsvIsNamedAfterItAndHoldsTheBlock) {
  EXPECT_EQ(eostab::provenance_sidecar_name("i-nftsmc.csv"), "i-nftsmc.provenance.json");
  EXPECT_EQ(eostab::provenance_sidecar_name("step/smc.csv"), "step/smc.provenance.json");
  EXPECT_EQ(eostab::provenance_sidecar_name("pid.a0.5.frf.csv"), "pid.a0.5.frf.provenance.json");
  EXPECT_EQ(eostab::provenance_sidecar_name("out/trace"), "out/trace.provenance.json");
  EXPECT_EQ(eostab::provenance_sidecar_name(".csv"), ".csv.provenance.json");  // no stem: appended
  eostab::ProvenanceInput in;
  in.scenario = "step";
  in.set = {"duration_s=2"};
  const json block = eostab::provenance("eostab.trace", 3, in);
  const std::string text = eostab::provenance_sidecar("step/smc.csv", block);
  EXPECT_EQ(text.back(), '\n');
  const json doc = json::parse(text);
  EXPECT_EQ(doc, (json{{"file", "smc.csv"}, {"provenance", block}}));
  EXPECT_EQ(eostab::provenance_from_sidecar(text, "smc.provenance.json"), block);
}

TEST(Provenance, AFileThatIsNoProvenanceFileIsALocatedError) {
  for (const std::string text : {"{\"file\": \"a.csv\"}", "[]", "{\"provenance\": {}}", "{\"provenance\": 3}"}) {
    try {
      (void)eostab::provenance_from_sidecar(text, "a.provenance.json");
      ADD_FAILURE() << text;
    } catch (const eostab::ScenarioError& e) {
      EXPECT_EQ(e.file(), "a.provenance.json") << text;
      EXPECT_EQ(e.key(), "provenance") << text;
    }
  }
  EXPECT_THROW((void)eostab::provenance_from_sidecar("{\"provenance\": ", "b.json"), eostab::ScenarioError);
}

}  // namespace

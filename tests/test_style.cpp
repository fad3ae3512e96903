// One colour and one dash per controller name, in every figure and on the
// page (issue 24 item 5), and the figures' typesetting and shared axes.
#include <gtest/gtest.h>

#include <regex>
#include <cstdint>
#include <iterator>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_harness.hpp"
#include "eostab/io/plot.hpp"
#include "eostab/io/style.hpp"
#include "eostab/serve/api.hpp"

namespace {

using namespace eostab;

TEST(LineStyles, EachShippedControllerHasItsOwnColourAndDash) {
  std::set<std::string> colours;
  for (const io::LineStyle& s : io::kControllerStyles) {
    EXPECT_EQ(io::controller_style(s.name).colour, std::string(s.colour)) << s.name;
    EXPECT_TRUE(colours.insert(s.colour).second) << s.name << " shares its colour";
    EXPECT_TRUE(std::regex_match(s.colour, std::regex("#[0-9a-f]{6}"))) << s.colour;
    EXPECT_GE(s.dash, 1);
    EXPECT_LE(s.dash, 5);
  }
  EXPECT_EQ(io::gnuplot_style("i-nftsmc"), "lines lw 2 lc rgb '#0072b2' dt 1");
  EXPECT_EQ(io::gnuplot_style("smc", "linespoints lw 2 pt 7 ps 0.6"), "linespoints lw 2 pt 7 ps 0.6 lc rgb '#d55e00' dt 2");
  EXPECT_EQ(io::gnuplot_style("smc", "points pt 5 ps 1.6"), "points pt 5 ps 1.6 lc rgb '#d55e00'");  // no dash on points
  // another name: a colour of the extra palette from the name alone, none of the table's
  const io::LineStyle a = io::controller_style("smc-fast");
  EXPECT_EQ(std::string(a.colour), io::controller_style("smc-fast").colour);
  EXPECT_EQ(colours.count(a.colour), 0u);
  bool in_extra = false;
  for (const char* c : io::kExtraColours) in_extra = in_extra || std::string(c) == a.colour;
  EXPECT_TRUE(in_extra);
  // FNV-1a (32 bits) of the name picks it
  std::uint32_t h = 2166136261u;
  for (char c : std::string("smc-fast")) h = (h ^ static_cast<unsigned char>(c)) * 16777619u;
  EXPECT_EQ(std::string(a.colour), io::kExtraColours[h % std::size(io::kExtraColours)]);
}

TEST(LineStyles, TypesetOnlyWhereAskedStackedPanelsShareTheirXAxis) {
  Figure e;
  e.title = "tracking error";
  e.xlabel = "time t [s]";
  e.ylabel = "tracking error e = θ − θ_{d} [rad]";
  e.series.push_back({"my_law", {0.5, 1.0, 2.0}, {1.0, -2.0, 3.0}, io::gnuplot_style("my_law")});
  Figure f = e;
  f.ylabel = "|e| [rad]";
  f.logscale_y = true;
  f.series[0].x = {0.25, 4.0};
  f.series[0].y = {1.0, 2.0};
  const std::string s = figure_stack_script({e, f}, "a_b", "x", 0);
  EXPECT_NE(s.find("set ylabel 'tracking error e = θ − θ_{d} [rad]' enhanced"), std::string::npos) << s;
  EXPECT_NE(s.find("title 'my_law' noenhanced"), std::string::npos) << s;  // a name keeps its underscore
  EXPECT_NE(s.find("title 'a_b' noenhanced"), std::string::npos) << s;
  // the same plot area in both panels, one x range from the data of both
  EXPECT_NE(s.find("set lmargin at screen 0.09\nset rmargin at screen 0.76\nset xrange [0.25:4]\n"), std::string::npos)
      << s;
  // one panel on a log x axis stops at its data
  Figure bode;
  bode.logscale_x = true;
  bode.series.push_back({"smc", {0.1, 50.0}, {1.0, 2.0}, ""});
  EXPECT_NE(figure_script(bode, "b", 0).find("set autoscale xfix\n"), std::string::npos);
}

TEST(LineStyles, ThePageGetsTheColoursTheFiguresUse) {
  const nlohmann::json p = serve::parameters_json(
      {eostab::testing::shipped_scenario("sine-disturbed.toml"), "sine-disturbed.toml", {}}, serve::Limits{});
  ASSERT_TRUE(p.contains("styles"));
  for (const char* name : {"i-nftsmc", "nftsmc-fixed", "smc"}) {
    EXPECT_EQ(p["styles"][name]["colour"], io::controller_style(name).colour) << name;
    EXPECT_EQ(p["styles"][name]["dash"], io::controller_style(name).dash) << name;
  }
}

}  // namespace

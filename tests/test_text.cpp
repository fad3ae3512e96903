// Text tables aligned by display width (eostab/io/text.hpp): what a terminal
// shows, counted by hand for each string.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "cli_harness.hpp"
#include "eostab/io/text.hpp"

using eostab::io::display_width;

TEST(DisplayWidth, CountsColumnsNotBytes) {
  EXPECT_EQ(display_width(""), 0u);
  EXPECT_EQ(display_width("rad/s"), 5u);
  EXPECT_EQ(display_width("rad·s"), 5u);       // U+00B7: 2 bytes, 1 column
  EXPECT_EQ(display_width("rad/s²"), 6u);      // U+00B2: 2 bytes, 1 column
  EXPECT_EQ(display_width("N·m·s/rad"), 9u);
  EXPECT_EQ(display_width("\u00e9"), 1u);       // é precomposed
  EXPECT_EQ(display_width("e\u0301"), 1u);      // e + combining acute: 3 bytes, 1 column
  EXPECT_EQ(display_width("D\u0302"), 1u);      // D̂ as the tables write it
  EXPECT_EQ(display_width("|D-D\u0302|"), 5u);
  EXPECT_EQ(display_width("\u65e5\u672c"), 4u);  // two CJK ideographs, 2 columns each
  EXPECT_EQ(display_width("\U0001F642"), 2u);   // an emoji: 4 bytes, 2 columns
  EXPECT_EQ(display_width("a\u200bb"), 2u);     // zero-width space
  EXPECT_EQ(display_width("a\tb"), 2u);         // a control character takes no column
  EXPECT_EQ(display_width("\xff\xfe"), 2u);     // invalid UTF-8: one per byte
  EXPECT_EQ(display_width("\xe2\x82"), 2u);     // a truncated sequence: one per byte
}

TEST(DisplayWidth, PadsAndTruncatesByColumns) {
  using eostab::io::pad_left;
  using eostab::io::pad_right;
  using eostab::io::truncate_to_width;
  EXPECT_EQ(pad_right("rad/s\u00b2", 8), "rad/s\u00b2  ");
  EXPECT_EQ(pad_left("D\u0302", 3), "  D\u0302");
  EXPECT_EQ(pad_right("toolong", 3), "toolong");
  EXPECT_EQ(truncate_to_width("short", 10), "short");
  EXPECT_EQ(truncate_to_width("abcdefghij", 6), "abc...");
  // Never inside a sequence, and a combining mark stays with its letter.
  EXPECT_EQ(truncate_to_width("\u00b7\u00b7\u00b7\u00b7\u00b7\u00b7", 5), "\u00b7\u00b7...");
  EXPECT_EQ(truncate_to_width("aD\u0302bcdef", 6), "aD\u0302b...");  // 3 columns kept + "..."
  EXPECT_EQ(truncate_to_width("aD\u0302bcdef", 5), "aD\u0302...");
  EXPECT_EQ(display_width(truncate_to_width("\u65e5\u672c\u8a9e\u65e5\u672c", 6)), 5u);  // 2 + 3: a wide char does not fit
}

namespace {
std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}
/// The display column where `needle` starts in `line`.
std::size_t column_of(const std::string& line, const std::string& needle) {
  const std::size_t at = line.find(needle);
  return at == std::string::npos ? std::string::npos : display_width(line.substr(0, at));
}
}  // namespace

TEST(RenderTable, AlignsCellsWithMultibyteText) {
  const std::string t = eostab::io::render_table({"key", "unit", "value"}, {{"inertia", "kg·m²", "0.7"},
                                                                            {"observer", "rad/s²", "12"},
                                                                            {"k", "-", "2.5"}},
                                               {eostab::io::Align::kLeft, eostab::io::Align::kLeft, eostab::io::Align::kLeft});
  const auto l = lines(t);
  ASSERT_EQ(l.size(), 5u);
  EXPECT_EQ(l[0], "key       unit    value");
  EXPECT_EQ(l[1], std::string(23, '-'));
  EXPECT_EQ(l[2], "inertia   kg·m²   0.7");
  EXPECT_EQ(l[3], "observer  rad/s²  12");
  EXPECT_EQ(l[4], "k         -       2.5");
  // The default alignment: the middle columns to the right, as numbers are.
  const auto r = lines(eostab::io::render_table({"name", "gain [rad/s²]", "note"}, {{"a", "1.5", "x"}}));
  EXPECT_EQ(r[2], "a               1.5  x");
}

TEST(RenderTable, ListAlignsEveryUnitColumn) {
  // `eostab list` with units holding '·' and '²': every row's default column starts
  // at the same display column as the header's.
  const eostab::testing::TempDir dir;
  for (const char* section : {"plant", "friction", "controller"}) {
    const auto r = eostab::testing::run_cli(dir.path(), {"list", section});
    ASSERT_EQ(r.status, 0) << r.err;
    const auto l = lines(r.out);
    std::size_t header = l.size(), multibyte = 0;
    for (std::size_t i = 0; i < l.size(); ++i)
      if (l[i].rfind("  key ", 0) == 0) header = i;
    ASSERT_LT(header, l.size()) << r.out;
    const std::size_t at = column_of(l[header], "default");
    for (std::size_t i = header + 1; i < l.size() && l[i].rfind("  ", 0) == 0; ++i) {
      if (display_width(l[i]) != l[i].size()) ++multibyte;
      // The unit cell is padded to the same width: the cell after it starts at `at`.
      const std::string& row = l[i];
      std::size_t spaces = 0, field = 0;
      std::size_t start_of_third = std::string::npos;
      for (std::size_t b = 2; b < row.size(); ++b) {
        if (row[b] == ' ') {
          ++spaces;
        } else {
          if (spaces >= 2 && ++field == 2) {
            start_of_third = display_width(row.substr(0, b));
            break;
          }
          spaces = 0;
        }
      }
      EXPECT_EQ(start_of_third, at) << section << ": " << row;
    }
    if (std::string(section) == "plant") {
      EXPECT_GT(multibyte, 0u) << "no multibyte unit to test in " << section;
    }
  }
}

// The number and quoting helpers of messages: values worked out by hand.
TEST(MessageText, NumbersAndQuotes) {
  using eostab::io::in_quotes;
  using eostab::io::number_text;
  using eostab::io::shortest_text;
  EXPECT_EQ(number_text(0.1), "0.1");
  EXPECT_EQ(number_text(1.0 / 3.0), "0.3333333333");      // 10 significant digits
  EXPECT_EQ(number_text(6.02214076e23), "6.02214076e+23");
  EXPECT_EQ(number_text(-2.5e-7), "-2.5e-07");
  EXPECT_EQ(shortest_text(0.1), "0.1");                   // the shortest text that reads back as 0.1
  EXPECT_EQ(shortest_text(1.0 / 3.0), "0.3333333333333333");  // 16 digits are needed to read it back
  EXPECT_EQ(shortest_text(1e300), "1e+300");
  EXPECT_EQ(std::stod(shortest_text(0.1 + 0.2)), 0.1 + 0.2);  // 0.30000000000000004
  EXPECT_EQ(shortest_text(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(in_quotes("F"), "\"F\"");
  EXPECT_EQ(in_quotes(""), "\"\"");
}

// eostab: comma-separated number lists of the command line.
#include "eostab/io/number_list.hpp"

#include <charconv>
#include <cmath>

namespace eostab::io {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

std::string shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

std::vector<double> parse_number_list(const std::string& flag, const std::string& text, double low, double high,
                                      std::size_t max_items) {
  const std::string head = flag + " \"" + text + "\": ";
  std::vector<double> out;
  std::size_t start = 0;
  for (std::size_t item = 1;; ++item) {
    const std::size_t comma = text.find(',', start);
    const std::string raw = trim(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (raw.empty())
      throw NumberListError(head + "item " + std::to_string(item) + " is empty (expected numbers separated by commas, e.g. 0.2,0.3)");
    double v = 0;
    const auto r = std::from_chars(raw.data(), raw.data() + raw.size(), v);
    if (r.ec != std::errc() || r.ptr != raw.data() + raw.size() || !std::isfinite(v))
      throw NumberListError(head + "item " + std::to_string(item) + " is not a finite number (got \"" + raw + "\")");
    if (v < low || v > high)
      throw NumberListError(head + "item " + std::to_string(item) + " must lie in [" + shortest(low) + ", " +
                            shortest(high) + "] (got " + raw + ")");
    out.push_back(v);
    if (out.size() > max_items)
      throw NumberListError(head + "at most " + std::to_string(max_items) + " items (got more)");
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace eostab::io

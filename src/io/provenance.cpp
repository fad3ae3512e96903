#include "eostab/io/provenance.hpp"

#include <cstdio>

#include "eostab/io/error.hpp"
#include "eostab/io/parse.hpp"
#include "eostab/io/transaction.hpp"
#include "eostab/version.hpp"

namespace eostab {

std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t h) noexcept {
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;  // the 64-bit FNV prime
  }
  return h;
}

std::string scenario_hash(std::string_view canonical_text) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "fnv1a64:%016llx", static_cast<unsigned long long>(fnv1a64(canonical_text)));
  return buf;
}


ProvenanceInput provenance_input(const nlohmann::json& block) {
  ProvenanceInput in;
  if (!block.is_object()) return in;
  const auto str = [&](const char* k) {
    return block.contains(k) && block[k].is_string() ? block[k].get<std::string>() : std::string();
  };
  in.scenario = str("scenario");
  in.scenario_source = str("scenario_source");
  in.scenario_hash = str("scenario_hash");
  if (block.contains("set") && block["set"].is_array())
    for (const auto& v : block["set"])
      if (v.is_string()) in.set.push_back(v.get<std::string>());
  return in;
}

nlohmann::json provenance(std::string_view format, int format_version, const ProvenanceInput& in) {
  const auto or_null = [](const std::string& v) { return v.empty() ? nlohmann::json(nullptr) : nlohmann::json(v); };
  nlohmann::json j;
  j["format"] = std::string(format);
  j["format_version"] = format_version;
  j["eostab_version"] = version();
  j["git_commit"] = git_commit();
  j["git_dirty"] = git_dirty();
  j["scenario"] = or_null(in.scenario);
  j["scenario_source"] = or_null(in.scenario_source);
  j["scenario_hash"] = or_null(in.scenario_hash);
  j["set"] = in.set;
  return j;
}


namespace {
/// A value on one line: strings as they are (newlines folded), others as JSON.
std::string one_line(const nlohmann::json& v) {
  std::string s = v.is_string() ? v.get<std::string>() : v.dump();
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}
}  // namespace

std::string provenance_sidecar_name(std::string_view csv_name) {
  std::string name(csv_name);
  constexpr std::string_view kCsv = ".csv";
  if (name.size() > kCsv.size() && name.compare(name.size() - kCsv.size(), kCsv.size(), kCsv) == 0)
    name.resize(name.size() - kCsv.size());
  return name + ".provenance.json";
}

std::string provenance_sidecar(std::string_view csv_name, const nlohmann::json& block) {
  const std::size_t slash = csv_name.find_last_of('/');
  nlohmann::json j;
  j["file"] = std::string(slash == std::string_view::npos ? csv_name : csv_name.substr(slash + 1));
  j["provenance"] = block;
  return j.dump(2) + "\n";
}

nlohmann::json provenance_from_sidecar(std::string_view text, const std::string& source) {
  const nlohmann::json j = io::parse_json(text, source);
  if (!j.is_object() || !j.contains("provenance") || !j["provenance"].is_object() || !j["provenance"].contains("format"))
    throw ScenarioError(source, 0, 0, "provenance",
                        "expected a provenance file: an object with \"file\" and a \"provenance\" object holding "
                        "\"format\" (docs/output-format.md)");
  return j["provenance"];
}

void write_csv_with_provenance(io::OutputTransaction& tx, const std::string& name, std::string_view text,
                               const nlohmann::json& block) {
  tx.write_file(name, text);
  tx.write_file(provenance_sidecar_name(name), provenance_sidecar(name, block));
}

std::string provenance_csv_comments(const nlohmann::json& block) {
  std::string out;
  for (const auto& [key, value] : block.items()) {
    if (value.is_array()) {
      for (const auto& v : value) out += "# " + key + ": " + one_line(v) + "\n";
    } else {
      out += "# " + key + ": " + one_line(value) + "\n";
    }
  }
  return out;
}

nlohmann::json provenance_from_csv_comments(std::string_view text) {
  nlohmann::json block = nlohmann::json::object();
  bool any = false;
  std::size_t at = 0;
  while (at < text.size() && text[at] == '#') {
    std::size_t end = text.find('\n', at);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(at, end - at);
    at = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    line.remove_prefix(1);
    if (!line.empty() && line.front() == ' ') line.remove_prefix(1);
    const std::size_t colon = line.find(": ");
    const std::size_t bare = line.size() > 0 && line.back() == ':' ? line.size() - 1 : std::string_view::npos;
    const std::size_t split = colon != std::string_view::npos ? colon : bare;  // "# key:" is an empty value
    if (split == std::string_view::npos || split == 0 || line.substr(0, split).find(' ') != std::string_view::npos)
      continue;  // a free comment
    const std::string key(line.substr(0, split));
    const std::string value(split + 2 <= line.size() ? line.substr(split + 2) : std::string_view());
    any = true;
    if (key == "set") {
      block["set"].push_back(value);
    } else if (key == "format_version") {
      const nlohmann::json v = nlohmann::json::parse(value, nullptr, false);
      block[key] = v.is_number_integer() ? v : nlohmann::json(value);
    } else if (key == "git_dirty") {
      block[key] = value == "true" ? nlohmann::json(true) : value == "false" ? nlohmann::json(false) : nlohmann::json(value);
    } else if (key == "scenario" || key == "scenario_hash" || key == "scenario_source") {
      block[key] = value == "null" ? nlohmann::json(nullptr) : nlohmann::json(value);
    } else if (key == "eostab_version" || key == "format" || key == "git_commit") {
      block[key] = value;
    } else {
      const nlohmann::json v = nlohmann::json::parse(value, nullptr, false);
      block[key] = (v.is_null() && value == "null") || v.is_boolean() || v.is_number() ? v : nlohmann::json(value);
    }
  }
  if (any && !block.contains("set")) block["set"] = nlohmann::json::array();
  return block;
}

std::string provenance_markdown(const nlohmann::json& block) {
  std::string out;
  for (const auto& [key, value] : block.items()) {
    if (value.is_array()) {
      if (value.empty()) out += "- " + key + ": (none)\n";
      for (const auto& v : value) out += "- " + key + ": `" + one_line(v) + "`\n";
    } else {
      out += "- " + key + ": `" + one_line(value) + "`\n";
    }
  }
  return out;
}

}  // namespace eostab

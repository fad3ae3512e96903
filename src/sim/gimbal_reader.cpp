// The two-axis part of a scenario (docs/two-axis.md): [gimbal], [axis.yaw],
// [axis.pitch] and the body-rate file of [base_motion]. Read with the same
// Reader, the same key table and the same axis reader (read_axis) as the
// single axis, so every error is located and one line.
#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "eostab/sim/gimbal_spec.hpp"
#include "scenario_internal.hpp"

namespace eostab {

namespace {
constexpr const char* kBodyRateHeader = "t_s,p_rad_s,q_rad_s,r_rad_s";
}  // namespace

void parse_body_rate_csv(const std::string& text, const std::string& source, BaseProfile& p, BaseProfile& q,
                         BaseProfile& r) {
  std::istringstream in(text);
  std::string line;
  p = BaseProfile{};
  q = BaseProfile{};
  r = BaseProfile{};
  int lineno = 0;
  bool header = false;
  const auto bad = [&](const std::string& what) {
    throw std::runtime_error(source + ":" + std::to_string(lineno) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line != kBodyRateHeader) bad(std::string("header must be ") + kBodyRateHeader + " (got \"" + line + "\")");
      header = true;
      continue;
    }
    double v[4] = {0, 0, 0, 0};
    const char* b = line.data();
    const char* e = line.data() + line.size();
    for (int c = 0; c < 4; ++c) {
      const auto res = std::from_chars(b, e, v[c]);
      const bool last = c == 3;
      if (res.ec != std::errc{} || (last ? res.ptr != e : (res.ptr == e || *res.ptr != ',')) || !std::isfinite(v[c]))
        bad(std::string("expected four finite numbers ") + kBodyRateHeader + " (got \"" + line + "\")");
      b = res.ptr + 1;
    }
    if (!p.t_s.empty() && !(v[0] > p.t_s.back())) bad("t_s must increase strictly");
    for (BaseProfile* prof : {&p, &q, &r}) prof->t_s.push_back(v[0]);
    p.rate_rad_s.push_back(v[1]);
    q.rate_rad_s.push_back(v[2]);
    r.rate_rad_s.push_back(v[3]);
  }
  if (p.t_s.empty()) throw std::runtime_error(source + ": no samples (expected header " + kBodyRateHeader + " and rows)");
}

void require_single_axis(const Scenario& sc, const std::string& engine) {
  if (!sc.gimbal.two_axis) return;
  throw ScenarioError(sc.source, 0, 0, "gimbal.axes",
                      engine + " takes single-axis scenarios only, and this is a two-axis gimbal (axes = [\"yaw\", "
                               "\"pitch\"]): `eostab run` takes it; the other engines do not yet (docs/two-axis.md)");
}

namespace detail {

bool body_rate_header(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    return line == kBodyRateHeader;
  }
  return false;
}

void read_body_rates(const Reader& r, const std::string& text, const std::string& path, Scenario& sc) {
  BaseProfile p, q, rr;
  try {
    parse_body_rate_csv(text, path, p, q, rr);
  } catch (const std::runtime_error& e) {
    r.fail("file", e.what());
  }
  BodyRateSpec& body = sc.gimbal.body;
  for (BaseMotionSpec* s : {&body.p, &body.q, &body.r}) *s = sc.base_motion;  // kind csv, the file, the periods
  body.p.profile = std::make_shared<const BaseProfile>(std::move(p));
  body.q.profile = std::make_shared<const BaseProfile>(std::move(q));
  body.r.profile = std::make_shared<const BaseProfile>(std::move(rr));
  sc.base_motion.profile = body.q.profile;  // q: the rate about the pitch axis
}

namespace {

/// [axis] holds only [axis.yaw] and [axis.pitch].
const toml::table* axis_table(const toml::table& root, const char* name, const std::string& file) {
  const toml::table* axes = sub_table(root, "axis", file);
  if (axes == nullptr) return nullptr;
  for (auto&& [k, node] : *axes) {
    const std::string key(k.str());
    if (key != "yaw" && key != "pitch")
      fail_at(&node, file, "axis." + key, "unknown axis (expected [axis.yaw] or [axis.pitch])");
  }
  return sub_table(*axes, name, file);
}

}  // namespace

void read_gimbal(const toml::table& root, const std::string& file, FileAccess files, Scenario& sc) {
  (void)files;  // the axes open no file of their own
  GimbalSpec& g = sc.gimbal;
  const bool body_file = g.body.p.profile != nullptr;
  const toml::table* gt = sub_table(root, "gimbal", file);
  const toml::table* yaw_t = axis_table(root, "yaw", file);
  const toml::table* pitch_t = axis_table(root, "pitch", file);
  if (gt != nullptr) {
    const Reader r(*gt, schema::section("gimbal"), "gimbal", file);
    const toml::node* an = gt->get("axes");
    if (an != nullptr) {
      const toml::array* arr = an->as_array();
      std::string names;
      bool ok = arr != nullptr && !arr->empty();
      if (ok)
        for (const toml::node& n : *arr) {
          if (!n.is_string()) ok = false;
          else {
            if (!names.empty()) names += ',';
            names += *n.value<std::string>();
          }
        }
      if (!ok || (names != "yaw,pitch" && names != "pitch")) {
        std::string got;
        if (ok) {  // an array of strings: as written, ["roll"]
          got.push_back('[');
          for (const toml::node& n : *arr) {
            if (got.size() > 1) got.append(", ");
            got.append(quoted_text(*n.value<std::string>()));
          }
          got.push_back(']');
        } else {
          got = describe_node(*an);
        }
        r.fail("axes", "expected [\"yaw\", \"pitch\"] (outer to inner) or [\"pitch\"] (got " + got + ")");
      }
      g.two_axis = names == "yaw,pitch";
    }
    if (r.choice("coupling") == "rigid-body")
      r.fail("coupling", "\"rigid-body\" (Euler's equations with the frames' inertia tensors) is not implemented yet; "
                         "use \"kinematic\" (docs/two-axis.md)");
    g.coupling = GimbalCoupling::kKinematic;
  }
  if (!g.two_axis) {
    if (yaw_t != nullptr)
      fail_at(yaw_t, file, "axis.yaw", "a yaw axis needs [gimbal] axes = [\"yaw\", \"pitch\"]");
    if (body_file)
      fail_at(root["base_motion"]["file"].node(), file, "base_motion.file",
              "a body-rate file (t_s,p_rad_s,q_rad_s,r_rad_s) needs a two-axis gimbal ([gimbal] axes = [\"yaw\", "
              "\"pitch\"]); a single axis takes t_s,rate_rad_s");
  }
  // [axis.pitch]: the pitch axis written beside the yaw axis, instead of [plant] and its sections.
  if (pitch_t != nullptr) {
    for (const char* k : {"plant", "friction", "reference", "disturbance", "sensors", "actuator"})
      if (const toml::node* n = root.get(k))
        fail_at(n, file, k,
                std::string("the pitch axis is given as [axis.pitch]: give its ") + k +
                    " there ([axis.pitch." + k + "]), not at the top level");
    AxisSpec a = read_axis(pitch_t, "axis.pitch", "axis.pitch", *pitch_t, "axis.pitch.", file);
    check_reference_band(*pitch_t, "axis.pitch.", file, a.reference, sc.simulation.control_period_s);
    sc.nominal = a.nominal;
    sc.actual = a.actual;
    sc.initial_angle_rad = a.initial_angle_rad;
    sc.initial_rate_rad_s = a.initial_rate_rad_s;
    sc.friction = a.friction;
    sc.disturbances = std::move(a.disturbances);
    sc.reference = std::move(a.reference);
    sc.sensors = a.sensors;
    sc.actuator = a.actuator;
  }
  if (!g.two_axis) return;
  if (yaw_t == nullptr) fail_at(gt, file, "axis.yaw", "a two-axis gimbal needs the yaw axis's [axis.yaw] (its [plant] keys)");
  g.yaw = read_axis(yaw_t, "axis.yaw", "axis.yaw", *yaw_t, "axis.yaw.", file);
  check_reference_band(*yaw_t, "axis.yaw.", file, g.yaw.reference, sc.simulation.control_period_s);
  // The plant's input delay is a single-axis feature for now.
  const auto no_delay = [&](const toml::table* t, const std::string& path, double delay) {
    if (delay == 0.0) return;
    const toml::node* n = t != nullptr ? t->get("input_delay_s") : nullptr;
    fail_at(n != nullptr ? n : (t != nullptr ? static_cast<const toml::node*>(t) : &root), file, path + ".input_delay_s",
            "a plant input delay is not supported in a two-axis gimbal yet (docs/two-axis.md; got " +
                number_text(delay) + " s)");
  };
  no_delay(yaw_t, "axis.yaw", std::fmax(g.yaw.actual.input_delay_s, g.yaw.nominal.input_delay_s));
  no_delay(pitch_t != nullptr ? pitch_t : sub_table(root, "plant", file), pitch_t != nullptr ? "axis.pitch" : "plant",
           std::fmax(sc.actual.input_delay_s, sc.nominal.input_delay_s));
  // The body rates: a body-rate file gave p, q, r; a single-rate profile is q.
  if (!body_file) g.body.q = sc.base_motion;
}

}  // namespace detail
}  // namespace eostab

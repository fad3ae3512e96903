// eostab pareto: the convergence rule, and containment: a contained law's
// optimum written on the keys of the law that contains it (see
// eostab/pareto/pareto.hpp, kInclusions).
#include <cmath>
#include <map>

#include "eostab/core/controller.hpp"
#include "eostab/io/text.hpp"
#include "eostab/pareto/pareto.hpp"

namespace eostab::pareto {

bool converged(const std::optional<double>& half_objective, const std::optional<double>& full_objective) noexcept {
  if (!half_objective || !full_objective) return false;
  // half - full < 1 % of |half|: the second half of the budget moved the objective by less than 1 %
  return *half_objective - *full_objective < kConvergedRelative * std::fabs(*half_objective);
}

bool containment_holds(const std::optional<double>& law_objective,
                       const std::optional<double>& contained_objective) noexcept {
  if (!contained_objective) return true;  // nothing to beat
  return law_objective && *law_objective <= *contained_objective;
}

namespace {

/// Every key of a controller's type with its value as a number (a flag 0 or
/// 1, a choice its enum value), through the keys' declarations.
struct KeyValues {
  std::map<std::string, double> values;
  template <class U>
  void number(U& member, const char*, const core::Key& k) {
    values[k.key] = static_cast<double>(member);
  }
  void odd(int& member, const char*, const core::Key& k) { values[k.key] = member; }
  void flag(bool& member, const char*, const core::Key& k) { values[k.key] = member ? 1.0 : 0.0; }
  template <class E, unsigned N>
  void choice(E& member, const char*, const core::Key& k, const core::Choice<E> (&)[N]) {
    values[k.key] = static_cast<double>(static_cast<int>(member));
  }
  void group(const char*) {}
  void end_group() {}
};

std::map<std::string, double> key_values(const ControllerSpec& spec) {
  core::ControllerParams<double> p = spec.params;
  KeyValues v;
  core::describe(v, p, p.kind);
  return v.values;
}

}  // namespace

Mapping map_contained(const Inclusion& inclusion, const ControllerSpec& law,
                      const std::vector<tune::Parameter>& law_parameters, const ControllerSpec& contained) {
  using io::shortest_text;
  const std::map<std::string, double> mine = key_values(law);
  const std::map<std::string, double> theirs = key_values(contained);
  // The value each key of the law must have to be the contained law.
  std::map<std::string, double> target;
  for (const auto& [key, value] : theirs)
    if (mine.count(key) != 0) target[key] = value;
  for (const KeyValue& f : inclusion.fixed) target[f.key] = f.value;

  Mapping m;
  const auto inexact = [&](const std::string& why) {
    m.exact = false;
    m.note += (m.note.empty() ? "" : "; ") + why;
  };
  for (const tune::Parameter& p : law_parameters) {
    const auto t = target.find(p.key);
    const auto own = mine.find(p.key);
    const double v = t != target.end() ? t->second : own != mine.end() ? own->second : 0.0;
    if (t != target.end() && !(v >= p.low && v <= p.high))
      inexact(p.key + " = " + shortest_text(v) + " lies outside " + law.name + "'s tuned range [" +
              shortest_text(p.low) + ", " + shortest_text(p.high) + "]");
    m.values.push_back(v);
  }
  for (const auto& [key, value] : target) {
    bool tuned = false;
    for (const tune::Parameter& p : law_parameters) tuned = tuned || p.key == key;
    if (tuned) continue;
    const auto own = mine.find(key);
    if (own == mine.end()) {
      inexact(key + ": " + law.name + " has no such key");
    } else if (own->second != value) {
      inexact(key + ": " + law.name + " has " + shortest_text(own->second) + ", " + contained.name + " " +
              shortest_text(value) + " (not tuned)");
    }
  }
  return m;
}

}  // namespace eostab::pareto

// eostab: an open-loop command played from a file ([[controller]] type =
// "replay"): a recorded command or an `eostab excite` sequence, so that the
// simulator can produce the log an identification experiment would record.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace eostab {

/// A command sequence held between its samples (zero-order hold): row k holds
/// over [t_k, t_k+1), the last row over [t_N-1, t_N-1 + (t_N-1 - t_N-2)) (its
/// own spacing, as a player at that rate would), and the command is 0 V before
/// the first row and after the last (times within kSameInstant_s count as equal).
/// Times closer than this are the same instant (a tick i·dt against a row's decimal time) [s].
inline constexpr double kSameInstant_s = 1e-9;

struct CommandProfile {
  std::vector<double> t_s;  ///< strictly increasing, at least two rows
  std::vector<double> u_V;

  /// The command at time t [V]. `cursor` is the caller's position (start at
  /// 0); calls with non-decreasing t are amortised O(1). Real-time safe.
  [[nodiscard]] double at(double t_s_now, std::size_t& cursor) const noexcept;
  /// The end of the last row's hold [s].
  [[nodiscard]] double end_s() const noexcept;
};

/// Reads a command CSV with the named columns (SI units: s, V) through
/// read_csv_log; throws ScenarioError located in the file.
[[nodiscard]] CommandProfile read_command_profile(const std::string& path, const std::string& time_column,
                                                  const std::string& command_column);

}  // namespace eostab

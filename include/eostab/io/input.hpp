// eostab: the one door in. Every file eostab reads goes through InputFile:
// regular files only (a FIFO, a device, a socket or a directory is refused as
// soon as it is opened, without blocking and without reading a byte), at most
// a size limit per kind of file, and one message shape for every refusal:
//
//   PATH: cannot open the file (missing or unreadable)
//   PATH: is a directory, expected a scenario file (TOML)
//   PATH: is not a regular file, expected a scenario file (TOML)
//   PATH: is larger than the 16 MiB limit for a scenario file (TOML) (got 17825792 bytes)
//   PATH: read failed: Input/output error
//
// The errors are eostab::ScenarioError (exit status 2) located at the file.
// A new reader picks an InputKind (or makes one) and calls read_input(), or
// opens an InputFile and reads it line by line for files too big to hold.
#pragma once

#include <sys/stat.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "eostab/io/error.hpp"

namespace eostab::io {

inline constexpr std::uint64_t kKiB = 1024;
inline constexpr std::uint64_t kMiB = 1024 * kKiB;
inline constexpr std::uint64_t kGiB = 1024 * kMiB;

/// Size limits of the inputs [bytes] (docs/cli.md, "Limits").
inline constexpr std::uint64_t kMaxTomlInputBytes = 16 * kMiB;      ///< scenario, sweep and claims files
inline constexpr std::uint64_t kMaxCsvInputBytes = 1 * kGiB;        ///< a trace CSV, a base-rate profile
inline constexpr std::uint64_t kMaxJsonInputBytes = 16 * kMiB;      ///< a sweep manifest (sweep.json)
inline constexpr std::uint64_t kMaxJournalInputBytes = 256 * kGiB;  ///< a sweep journal (results.jsonl), read by lines
inline constexpr std::size_t kMaxLineBytes = 64 * kMiB;             ///< one line of a file read line by line

/// What is being read: the noun phrase of the messages and its size limit.
struct InputKind {
  const char* noun;  ///< "a scenario file (TOML)": "PATH: is a directory, expected <noun>"
  std::uint64_t max_bytes;
};

inline constexpr InputKind kScenarioFile{"a scenario file (TOML)", kMaxTomlInputBytes};
inline constexpr InputKind kSweepFile{"a sweep file (TOML)", kMaxTomlInputBytes};
inline constexpr InputKind kClaimsFile{"a claims file (TOML)", kMaxTomlInputBytes};
inline constexpr InputKind kTraceCsv{"a trace CSV", kMaxCsvInputBytes};
inline constexpr InputKind kBaseRateCsv{"a base-rate profile CSV (t_s,rate_rad_s)", kMaxCsvInputBytes};
inline constexpr InputKind kParetoResult{"a Pareto result (pareto.json)", kMaxJsonInputBytes};
inline constexpr InputKind kProvenanceFile{"a provenance file (NAME.provenance.json)", kMaxJsonInputBytes};
inline constexpr InputKind kSweepManifest{"a sweep manifest (sweep.json)", kMaxJsonInputBytes};
inline constexpr InputKind kSweepJournal{"a sweep journal (results.jsonl)", kMaxJournalInputBytes};

/// An input that cannot be read (missing, not a regular file, too large, a
/// read error). An InputError located at the file: exit status 2.
class FileError : public InputError {
 public:
  FileError(const std::string& path, const std::string& message);
};

/// "16 MiB", "1.5 GiB", "512 bytes": a byte count for messages.
[[nodiscard]] std::string byte_text(std::uint64_t bytes);

/// An open input file. The constructor opens without blocking (a FIFO with no
/// writer would otherwise block in open()), checks that it is a regular file
/// within kind.max_bytes, and only then allows reads. Reads past the limit (a
/// file that grows while it is read) throw, so no input is ever endless.
class InputFile {
 public:
  InputFile(std::string path, const InputKind& kind);
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  [[nodiscard]] const std::string& path() const noexcept { return path_; }
  /// The size when it was opened [bytes].
  [[nodiscard]] std::uint64_t size() const noexcept { return size_; }
  /// Reads up to n bytes; 0 at the end of the file.
  std::size_t read_some(char* buffer, std::size_t n);
  /// Everything from the current position to the end.
  [[nodiscard]] std::string read_all();
  /// The next line without its '\n' (and without a '\r' before it). Returns
  /// false at the end. `complete` (may be null) says whether the line ended
  /// with '\n' (false for a last line torn by an interrupted write). A line
  /// longer than kMaxLineBytes throws.
  bool read_line(std::string& line, bool* complete = nullptr);
  /// Line number of the line read last (1-based).
  [[nodiscard]] std::uint64_t line_number() const noexcept { return line_number_; }

 private:
  bool fill();
  std::string path_;
  InputKind kind_;
  int fd_{-1};
  std::uint64_t size_{0};
  std::uint64_t consumed_{0};
  std::uint64_t line_number_{0};
  std::string buffer_;
  std::size_t pos_{0};
  bool eof_{false};
};

/// Every file this process opened through the door in is remembered by its
/// device, inode and change time (lstat/fstat): an output is never published
/// over one of the command's own inputs (eostab/io/transaction.hpp), whatever
/// name reached it (a base-rate profile named by a scenario, a log, a shard's
/// journal). The change time keeps a new file on a reused inode number apart.
void remember_read(const struct stat& st);
[[nodiscard]] bool was_read(const struct stat& st);
/// Forgets every file read so far: where one process runs many commands (the
/// Python module), each writing call starts its own command, so that a file
/// an earlier call read is not taken for one of this call's inputs.
void forget_reads();

/// The whole file as text: the one call most readers need.
[[nodiscard]] std::string read_input(const std::string& path, const InputKind& kind);

}  // namespace eostab::io

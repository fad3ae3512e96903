// Resource limits and checked counts (eostab/io/limits.hpp).
#include "eostab/io/limits.hpp"

#include <limits>

#include "eostab/io/transaction.hpp"

namespace eostab::io {

std::optional<std::uint64_t> checked_mul(std::uint64_t a, std::uint64_t b) noexcept {
  std::uint64_t r = 0;
  if (__builtin_mul_overflow(a, b, &r)) return std::nullopt;
  return r;
}

std::optional<std::uint64_t> checked_add(std::uint64_t a, std::uint64_t b) noexcept {
  std::uint64_t r = 0;
  if (__builtin_add_overflow(a, b, &r)) return std::nullopt;
  return r;
}

std::uint64_t sat_mul(std::uint64_t a, std::uint64_t b) noexcept {
  return checked_mul(a, b).value_or(std::numeric_limits<std::uint64_t>::max());
}

std::uint64_t sat_add(std::uint64_t a, std::uint64_t b) noexcept {
  return checked_add(a, b).value_or(std::numeric_limits<std::uint64_t>::max());
}

std::string count_text(std::uint64_t n) {
  std::string digits = std::to_string(n);
  std::string out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

void check_estimate(const Estimate& e, const OutputTransaction* output) {
  if (e.memory_bytes > kMaxMemoryBytes)
    throw LimitError("needs " + byte_text(e.memory_bytes) + " of " + e.memory_what + " (limit " +
                     byte_text(kMaxMemoryBytes) + ")" + (e.memory_remedy.empty() ? "" : "; " + e.memory_remedy));
  if (output == nullptr) return;
  if (e.disk_bytes > kMaxOutputBytes)
    throw LimitError(output->target() + ": needs up to " + byte_text(e.disk_bytes) + " on disk for " + e.disk_what +
                     " (limit " + byte_text(kMaxOutputBytes) + ")" +
                     (e.disk_remedy.empty() ? "" : "; " + e.disk_remedy));
  const std::optional<std::uint64_t> free = output->free_bytes();
  if (free && e.disk_bytes > *free)
    throw LimitError(output->target() + ": needs up to " + byte_text(e.disk_bytes) + " on disk for " + e.disk_what +
                     ", but its file system has " + byte_text(*free) + " free" +
                     (e.disk_remedy.empty() ? "" : "; free some space or " + e.disk_remedy));
}

}  // namespace eostab::io

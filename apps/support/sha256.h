#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace derrick::app {

/// SHA-256 (FIPS 180-4), used to record which job file produced an output ("job_file_sha256" in
/// summary.json), so a result can be traced to its exact input.
///
/// Why our own: Debian 12 has no header-only SHA-256, and linking OpenSSL, nettle or libgcrypt for
/// one hash of a few-kilobyte file would add a system dependency to the program for ~100 lines
/// of code that the FIPS test vectors check completely. Not for security purposes: no constant-time
/// guarantees, no HMAC.
///
///   Sha256 hash;
///   hash.Update(part1);
///   hash.Update(part2);
///   std::string hex = Sha256::ToHex(hash.Finish());
class Sha256 final {
 public:
  using Digest = std::array<std::uint8_t, 32>;

  Sha256();
  /// Appends bytes to the message. May be called any number of times with any lengths.
  void Update(const void* data, std::size_t size);
  void Update(std::string_view data) { Update(data.data(), data.size()); }
  /// Pads, returns the digest and resets the object to hash a new message.
  Digest Finish();

  /// Lower-case hexadecimal, 64 characters.
  static std::string ToHex(const Digest& digest);

 private:
  void Reset();
  void Compress(const std::uint8_t* block);

  std::array<std::uint32_t, 8> state_;
  std::array<std::uint8_t, 64> buffer_;
  std::size_t buffer_size_ = 0;
  std::uint64_t message_bytes_ = 0;
};

/// Hex SHA-256 of `data`.
std::string Sha256Hex(std::string_view data);

/// Hex SHA-256 of the contents of a file, read in blocks. Throws InputError if the file cannot be
/// opened or read (it is the job file, an input).
std::string Sha256FileHex(const std::filesystem::path& path);

}  // namespace derrick::app

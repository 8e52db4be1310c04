#include "support/sha256.h"

#include <string>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "temp_dir.h"

namespace derrick::app {
namespace {

// Reference digests: FIPS 180-2, Appendix B (and the NIST "SHA-256 examples" document).
TEST_CASE("Sha256: FIPS 180-2 test vectors", "[app]") {
  CHECK(Sha256Hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(Sha256Hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  // The 448-bit message: its padding needs a second block.
  CHECK(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  CHECK(Sha256Hex("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu") ==
        "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
}

TEST_CASE("Sha256: one million 'a' fed in uneven pieces", "[app]") {
  const std::string block(1000, 'a');
  Sha256 hash;
  std::size_t fed = 0;
  for (std::size_t piece = 1; fed < 1000000; piece = piece % 997 + 1) {  // Pieces of 1..997 bytes.
    const std::size_t n = std::min(piece, 1000000 - fed);
    hash.Update(block.data(), n);
    fed += n;
  }
  CHECK(Sha256::ToHex(hash.Finish()) == "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  // Finish resets: the same object hashes the next message from scratch.
  hash.Update("abc");
  CHECK(Sha256::ToHex(hash.Finish()) == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST_CASE("Sha256: lengths around the padding boundary agree between one-shot and split input", "[app]") {
  for (std::size_t length : {55u, 56u, 57u, 63u, 64u, 65u, 119u, 120u, 128u}) {
    const std::string message(length, 'x');
    Sha256 split;
    split.Update(message.substr(0, length / 3));
    split.Update(message.substr(length / 3));
    INFO(length);
    CHECK(Sha256::ToHex(split.Finish()) == Sha256Hex(message));
  }
}

TEST_CASE("Sha256FileHex hashes the file's bytes and rejects a missing file", "[app]") {
  testing::TempDir tmp;
  testing::WriteFile(tmp.path() / "job.toml", "abc");
  CHECK(Sha256FileHex(tmp.path() / "job.toml") == Sha256Hex("abc"));
  CHECK_THROWS_AS(Sha256FileHex(tmp.path() / "missing.toml"), InputError);
}

}  // namespace
}  // namespace derrick::app

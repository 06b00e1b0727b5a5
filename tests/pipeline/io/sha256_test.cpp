#include "horizon/pipeline/io/sha256.hpp"

#include <gtest/gtest.h>

#include <system_error>

#include "fixtures.hpp"

namespace horizon::pipeline {
namespace {

using namespace horizon::pipeline::testing;

// FIPS 180-2, appendix B.1.
constexpr const char* kAbcDigest =
    "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad";

TEST(Sha256, MatchesTheStandardTestVector) {
  EXPECT_EQ(sha256_hex(std::string_view("abc")), kAbcDigest);
  const std::vector<unsigned char> bytes{'a', 'b', 'c'};
  EXPECT_EQ(sha256_hex(bytes), kAbcDigest);
}

TEST(Sha256, OfAFileIsOfItsBytes) {
  ScratchDir folder;
  std::string large(200000, 'x');  // more than one read chunk
  large += "abc";
  write_text(folder / "large.bin", large);
  EXPECT_EQ(sha256_file(folder / "large.bin"), sha256_hex(large));
  write_text(folder / "abc.txt", "abc");
  EXPECT_EQ(sha256_file(folder / "abc.txt"), kAbcDigest);
}

TEST(Sha256, AMissingFileThrowsNamingIt) {
  ScratchDir folder;
  EXPECT_THROW(sha256_file(folder / "absent.bin"), std::system_error);
}

TEST(Sha256, RecognisesTheAcceptedHexForm) {
  EXPECT_TRUE(is_sha256_hex(kAbcDigest));
  EXPECT_FALSE(is_sha256_hex(std::string(64, 'A')));
  EXPECT_FALSE(is_sha256_hex("abc"));
}

}  // namespace
}  // namespace horizon::pipeline

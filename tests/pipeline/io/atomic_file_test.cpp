#include "horizon/pipeline/io/atomic_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <system_error>

#include "fixtures.hpp"

namespace horizon::pipeline {
namespace {

using namespace horizon::pipeline::testing;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

TEST(AtomicFile, WritesTheBytesAndLeavesNoTemporaryFile) {
  ScratchDir folder;
  write_file_atomically(folder / "a.json", std::string_view("{\"x\": 1}\n"));
  EXPECT_EQ(read_text(folder / "a.json"), "{\"x\": 1}\n");
  EXPECT_THAT(list_files(folder.path()), ElementsAre("a.json"));
}

TEST(AtomicFile, ReplacesAnExistingFile) {
  ScratchDir folder;
  write_text(folder / "a.bin", "old contents, longer than the new ones");
  const std::vector<unsigned char> bytes{0, 1, 2, 255};
  write_file_atomically(folder / "a.bin", bytes);
  EXPECT_EQ(read_bytes(folder / "a.bin"), bytes);
  EXPECT_THAT(list_files(folder.path()), ElementsAre("a.bin"));
}

TEST(AtomicFile, AFailedRenameLeavesTheTargetAndNoTemporaryFile) {
  ScratchDir folder;
  // A non-empty folder in the way: the data is written, the rename fails.
  fs::create_directory(folder / "in-the-way");
  write_text(folder / "in-the-way/keep.txt", "kept");
  try {
    write_file_atomically(folder / "in-the-way", std::string_view("new"));
    FAIL() << "renaming over a non-empty folder succeeded";
  } catch (const std::system_error& error) {
    EXPECT_THAT(error.what(), HasSubstr((folder / "in-the-way").string()));
  }
  EXPECT_THAT(list_files(folder.path()), ElementsAre("in-the-way/keep.txt"));
  EXPECT_EQ(read_text(folder / "in-the-way/keep.txt"), "kept");
}

TEST(AtomicFile, AMissingFolderIsAnErrorNamingTheFile) {
  ScratchDir folder;
  try {
    write_file_atomically(folder / "no/such/a.txt", std::string_view("x"));
    FAIL() << "wrote into a folder that does not exist";
  } catch (const std::system_error& error) {
    EXPECT_THAT(error.what(), HasSubstr("no/such/a.txt"));
    EXPECT_EQ(error.code(), std::errc::no_such_file_or_directory);
  }
}

}  // namespace
}  // namespace horizon::pipeline

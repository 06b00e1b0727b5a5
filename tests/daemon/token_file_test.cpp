// api.token_file checked at start-up (issue 14, defect 6): modes 0644 and 0666
// and a symbolic link to /etc/passwd used to start silently, and a token with
// an embedded newline started and could never match. Each is refused in one
// line naming the file and what to do; a trailing newline stays fine.

#include "horizon/daemon/app/token_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "horizon/daemon/app/daemon.hpp"
#include "scratch_dir.hpp"

namespace horizon::daemon::testing {
namespace {

namespace fs = std::filesystem;

constexpr const char* kToken = "Zq3vP9xL2mR8tB4kW6yN1cF5";  // 24 characters

class TokenFile : public ::testing::Test {
 protected:
  // Writes `text` to the token file with `mode`; its path.
  std::string write(const std::string& text, mode_t mode = 0600) const {
    const fs::path file = dir_ / "token";
    fs::remove(file);
    std::ofstream(file, std::ios::binary) << text;
    EXPECT_EQ(::chmod(file.c_str(), mode), 0);
    return file.string();
  }

  // The start-up refusal for `file`, checked to be one line naming it.
  std::string refusal(const std::string& file) const {
    try {
      read_token_file(file, "rig.json");
    } catch (const StartupFailure& failure) {
      const std::string message = failure.what();
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
      EXPECT_EQ(message.rfind("rig.json: api.token_file: " + file, 0), 0U) << message;
      return message;
    }
    ADD_FAILURE() << file << " was accepted";
    return "";
  }

  horizon::testing::ScratchDir dir_{"horizon-token-test"};
};

TEST_F(TokenFile, AnOwnerOnlyFileWithATrailingNewlineGivesTheToken) {
  EXPECT_EQ(read_token_file(write(std::string(kToken) + "\n"), "rig.json"), kToken);
  EXPECT_EQ(read_token_file(write(std::string(kToken) + "\r\n"), "rig.json"), kToken);
  EXPECT_EQ(read_token_file(write(kToken), "rig.json"), kToken);
}

TEST_F(TokenFile, GroupReadableFor640WithGroupHorizondIsFine) {
  EXPECT_EQ(read_token_file(write(kToken, 0640), "rig.json"), kToken);
}

TEST_F(TokenFile, AFileOthersMayReadIsRefused) {
  const std::string file = write(kToken, 0644);
  const std::string message = refusal(file);
  EXPECT_NE(message.find("is readable by other users (mode 0644): chmod 600 " + file),
            std::string::npos)
      << message;
}

TEST_F(TokenFile, AFileOthersMayWriteIsRefused) {
  EXPECT_NE(refusal(write(kToken, 0666)).find("readable and writable by other users (mode 0666)"),
            std::string::npos);
  EXPECT_NE(refusal(write(kToken, 0602)).find("is writable by other users (mode 0602)"),
            std::string::npos);
}

TEST_F(TokenFile, AGroupWritableFileIsRefused) {
  const std::string file = write(kToken, 0660);
  EXPECT_NE(refusal(file).find("is writable by its group (mode 0660): chmod 640 " + file),
            std::string::npos);
}

TEST_F(TokenFile, ASymbolicLinkIsRefusedEvenToAGoodFile) {
  const fs::path link = dir_ / "link";
  fs::create_symlink("/etc/passwd", link);
  EXPECT_NE(refusal(link.string()).find("is a symbolic link: point api.token_file at the file"),
            std::string::npos);
  const fs::path good = write(kToken);
  fs::remove(link);
  fs::create_symlink(good, link);
  EXPECT_NE(refusal(link.string()).find("is a symbolic link"), std::string::npos);
}

TEST_F(TokenFile, SomethingOtherThanAPlainFileIsRefused) {
  const fs::path fifo = dir_ / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(refusal(fifo.string()).find("is not a regular file"), std::string::npos)
      << "and the start-up did not wait for a writer";
  const fs::path folder = dir_ / "folder";
  fs::create_directory(folder);
  ::chmod(folder.c_str(), 0700);
  EXPECT_NE(refusal(folder.string()).find("is not a regular file"), std::string::npos);
}

TEST_F(TokenFile, AFileOfAnotherUserIsRefused) {
  if (::geteuid() != 0) {
    GTEST_SKIP() << "only root can give a file to another user";
  }
  const std::string file = write(kToken);
  ASSERT_EQ(::chown(file.c_str(), 65534, 65534), 0);
  EXPECT_NE(refusal(file).find("is owned by uid 65534, neither root nor the user horizond runs as"),
            std::string::npos);
}

TEST_F(TokenFile, ATokenWithAnEmbeddedNewlineIsRefused) {
  const std::string message = refusal(write("Zq3vP9xL2mR8\ntB4kW6yN1cF5\n"));
  EXPECT_NE(message.find("holds more than one line"), std::string::npos) << message;
}

TEST_F(TokenFile, WhiteSpaceOrControlCharactersInsideAreRefused) {
  EXPECT_NE(refusal(write("Zq3vP9xL2mR8 tB4kW6yN1cF5")).find("holds a space at character 13"),
            std::string::npos);
  EXPECT_NE(refusal(write(" Zq3vP9xL2mR8tB4kW6yN1cF5")).find("holds a space at character 1"),
            std::string::npos);
  EXPECT_NE(refusal(write("Zq3vP9xL2mR8\ttB4kW6yN1cF5")).find("holds a tab"), std::string::npos);
  EXPECT_NE(refusal(write("Zq3vP9xL2mR8\x1b[0mtB4kW6y"))
                .find("holds a control character (0x1B) at character 13"),
            std::string::npos);
  EXPECT_NE(refusal(write("Zq3vP9xL2mR8\xc3\xa9tB4kW6yN1cF5")).find("a byte outside ASCII (0xC3)"),
            std::string::npos);
}

TEST_F(TokenFile, ATokenTooShortToBeSecretIsRefused) {
  const std::string file = write("s3cret\n");
  const std::string message = refusal(file);
  EXPECT_NE(message.find("holds a token of 6 characters, too short to be secret: use at least 16"),
            std::string::npos)
      << message;
  EXPECT_EQ(read_token_file(write("0123456789abcdef"), "rig.json"), "0123456789abcdef")
      << "16 characters are enough";
}

TEST_F(TokenFile, AnEmptyOrMissingFileIsRefused) {
  EXPECT_NE(refusal(write("\n")).find("is empty; put the token in it"), std::string::npos);
  const std::string missing = (dir_ / "missing").string();
  try {
    read_token_file(missing, "rig.json");
    ADD_FAILURE() << "a missing token file was accepted";
  } catch (const StartupFailure& failure) {
    EXPECT_EQ(std::string(failure.what()),
              "rig.json: api.token_file: cannot read " + missing + " (No such file or directory)");
  }
}

}  // namespace
}  // namespace horizon::daemon::testing

// A disk that fills up under the store (issue 14, defect 3): every refused
// write is disk_full naming what could not be written and how big it is; what
// happened is never lost, even when the manifest saying so cannot be written:
// the store holds it in memory, reports it, and writes it once there is room.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "horizon/daemon/store/durable_writer.hpp"
#include "horizon/daemon/store/session_store.hpp"
#include "horizon/daemon/store/store_error.hpp"
#include "horizon/pipeline/io/sha256.hpp"
#include "store_fixtures.hpp"

namespace horizon::daemon {
namespace {

namespace fs = std::filesystem;
using namespace horizon::daemon::testing;
using nlohmann::json;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::Not;

StoreError store_error_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const StoreError& error) {
    return error;
  }
  ADD_FAILURE() << "no StoreError was thrown";
  return StoreError(StoreErrorCode::Io, "");
}

class StoreDiskFull : public ::testing::Test {
 protected:
  void SetUp() override {
    store_ = SessionStore::open(dir_.path(), fakes_.options());
    make_calibration(*store_);
    id_ = store_->create_session(session_request()).id;
    store_->write_session_image(id_, ImageSlot::dark(), frame(7));
    store_->write_session_image(id_, ImageSlot::target("N"), frame(8));
    fakes_.space->set(12'000);
  }

  fs::path folder() const { return dir_.path() / "sessions" / id_; }
  json on_disk() const { return read_json(folder() / "session.json"); }
  // Files the atomic writes left behind (there must be none).
  std::vector<std::string> temporaries() const {
    std::vector<std::string> found;
    for (const auto& entry : fs::recursive_directory_iterator(dir_.path()))
      if (entry.path().filename().string().find(".tmp-") != std::string::npos)
        found.push_back(entry.path().string());
    return found;
  }

  ScratchDir dir_{"horizon-store-test", ScratchDir::Medium::memory_if_available};
  Fakes fakes_;
  std::unique_ptr<SessionStore> store_;
  std::string id_;
};

TEST_F(StoreDiskFull, AnImageThatCannotBeWrittenIsDiskFullNamingItsFileAndSize) {
  fakes_.writer->fill_now();
  const std::string before = read_text(folder() / "session.json");
  const StoreError error =
      store_error_of([&] { store_->write_session_image(id_, ImageSlot::target("NE"), frame(9)); });
  EXPECT_EQ(error.code(), StoreErrorCode::DiskFull);
  EXPECT_THAT(error.what(), HasSubstr("cannot store target/NE.png of session " + id_ + " ("));
  EXPECT_THAT(error.what(), HasSubstr(" kB): the disk is full (12 kB free)"));
  EXPECT_THAT(error.what(), Not(HasSubstr(dir_.path().string())));
  EXPECT_FALSE(fs::exists(folder() / "target/NE.png"));
  EXPECT_EQ(read_text(folder() / "session.json"), before);
  EXPECT_THAT(temporaries(), IsEmpty());
  EXPECT_EQ(store_->session(id_).state, kCapturing);
  EXPECT_THAT(store_->session(id_).missing.target, Not(::testing::Contains("N")));
}

// A statvfs that takes its time (a network file system), between the refusal
// and the StoreError.
class SlowFreeSpace final : public FreeSpaceProbe {
 public:
  std::uintmax_t available_bytes(const std::filesystem::path&) const override {
    std::this_thread::sleep_for(kDelay);
    return 0;
  }
  static constexpr std::chrono::milliseconds kDelay{400};
};

TEST(DurableWriterDiskFull, TheErrorIsTimedWhenTheFileSystemRefusedNotWhenItWasThrown) {
  // Two threads hitting a full disk: the sequencer reports the write refused
  // first, so the time must be the refusal's, whatever came between.
  const ScratchDir dir{"horizon-durable-test"};
  const auto writer = std::make_shared<FakeFileWriter>();
  writer->fill_now();
  const DurableWriter disk(writer, std::make_shared<SlowFreeSpace>(), dir.path());
  const auto before = std::chrono::steady_clock::now();
  const StoreError error =
      store_error_of([&] { disk.write(dir.path() / "lamps.json", std::string_view("{}"), "x"); });
  const auto caught = std::chrono::steady_clock::now();
  EXPECT_EQ(error.code(), StoreErrorCode::DiskFull);
  EXPECT_GE(error.when(), before);
  // The probe's 400 ms lie between the refusal and the catch; the refusal
  // itself is a lock and a throw, given half of that on a starved machine.
  EXPECT_GE(caught - before, SlowFreeSpace::kDelay);
  EXPECT_LT(error.when() - before, SlowFreeSpace::kDelay / 2);
}

TEST_F(StoreDiskFull, AnImageStoredWhoseManifestCannotBeWrittenIsKeptRecordedInMemory) {
  fakes_.writer->fill_at(file_named("session.json"));
  const StoreError error =
      store_error_of([&] { store_->write_session_image(id_, ImageSlot::target("NE"), frame(9)); });
  EXPECT_EQ(error.code(), StoreErrorCode::DiskFull);
  EXPECT_THAT(error.what(), HasSubstr("session.json of session " + id_));
  // The image is durable; the store says so although session.json does not yet.
  const std::string sha256 = pipeline::sha256_file(folder() / "target/NE.png");
  EXPECT_FALSE(on_disk()["images"]["target"].contains("NE"));
  EXPECT_EQ(store_->session_manifest(id_).target.at("NE").sha256, sha256);
  EXPECT_THAT(store_->missing_images(id_).target, ElementsAre("E", "SE", "S", "SW", "W", "NW"));

  fakes_.writer->free_space();
  store_->sessions();  // any call writes what was held
  EXPECT_EQ(on_disk()["images"]["target"]["NE"]["sha256"], sha256);
  EXPECT_EQ(on_disk()["images"]["target"]["NE"]["bytes"],
            fs::file_size(folder() / "target/NE.png"));
}

TEST_F(StoreDiskFull, AFailureThatCannotBeWrittenIsReportedAndWrittenOnceThereIsRoom) {
  fakes_.writer->fill_now();
  const Failure failure{"disk_full", "cannot store target/NE.png: the disk is full"};
  EXPECT_EQ(store_error_of([&] { store_->fail_session(id_, failure); }).code(),
            StoreErrorCode::DiskFull);
  // Never `capturing` once the job ended: the listing and the session say failed.
  EXPECT_EQ(on_disk()["state"], "capturing");
  EXPECT_EQ(store_->session(id_).state, kFailed);
  EXPECT_EQ(store_->session(id_).failure, failure);
  ASSERT_EQ(store_->sessions().size(), 1u);
  EXPECT_EQ(store_->sessions()[0].state, kFailed);
  // Still full: another call changes nothing on disk, and loses nothing.
  EXPECT_EQ(on_disk()["state"], "capturing");

  fakes_.writer->free_space();
  EXPECT_EQ(store_->session(id_).state, kFailed);
  EXPECT_EQ(on_disk()["state"], "failed");
  EXPECT_EQ(on_disk()["failure"]["code"], "disk_full");
}

TEST_F(StoreDiskFull, ResumeOnAFullDiskIsRefusedAndChangesNothing) {
  store_->fail_session(id_, {"disk_full", "full"});
  fakes_.writer->fill_now();
  EXPECT_EQ(store_error_of([&] { store_->resume_session(id_); }).code(), StoreErrorCode::DiskFull);
  EXPECT_EQ(store_->session(id_).state, kFailed);
  EXPECT_EQ(on_disk()["state"], "failed");

  fakes_.writer->free_space();
  const SessionInfo resumed = store_->resume_session(id_);
  EXPECT_EQ(resumed.state, kCapturing);
  EXPECT_THAT(resumed.missing.target, ElementsAre("NE", "E", "SE", "S", "SW", "W", "NW"));
}

TEST_F(StoreDiskFull, RecoveryOnAFullDiskOpensTheStoreAndHoldsTheInterruption) {
  store_.reset();  // as kill -9 leaves it: `capturing` on disk
  fakes_.writer->fill_now();
  store_ = SessionStore::open(dir_.path(), fakes_.options());
  EXPECT_THAT(store_->recovery().interrupted, ElementsAre("session " + id_));
  ASSERT_EQ(store_->recovery().unsaved.size(), 1u);
  EXPECT_THAT(store_->recovery().unsaved[0], HasSubstr("the disk is full"));
  EXPECT_EQ(store_->session(id_).state, kInterrupted);
  EXPECT_EQ(on_disk()["state"], "capturing");

  fakes_.writer->free_space();
  store_->sessions();
  EXPECT_EQ(on_disk()["state"], "interrupted");
}

TEST_F(StoreDiskFull, DeletingASessionFreesItsHeldRecordToo) {
  store_->interrupt_session(id_);
  fakes_.writer->fill_now();
  EXPECT_THROW(store_->fail_session(id_, {"disk_full", "full"}), StoreError);
  store_->delete_session(id_);
  EXPECT_FALSE(fs::exists(folder()));
  fakes_.writer->free_space();
  EXPECT_THAT(store_->sessions(), IsEmpty());
  EXPECT_FALSE(fs::exists(folder()));  // not brought back by writing the held record
}

// ---- the maps folder --------------------------------------------------------

class StoreMaps : public StoreDiskFull {
 protected:
  fs::path maps() const { return folder() / "maps"; }
  std::vector<std::string> hidden_folders() const {
    std::vector<std::string> found;
    for (const auto& entry : fs::directory_iterator(folder()))
      if (entry.path().filename().string().starts_with("."))
        found.push_back(entry.path().filename().string());
    return found;
  }
};

TEST_F(StoreMaps, AFullDiskWhileWritingTheMapsLeavesNoStagingFolderAndTheOldMaps) {
  store_->replace_maps(id_, [](const fs::path& staging, const DurableWriter& disk) {
    disk.write(staging / "maps.json", std::string_view("{\"old\": true}"), "maps.json");
  });
  fakes_.writer->fill_at(file_named("preview.png"));
  const StoreError error = store_error_of([&] {
    store_->replace_maps(id_, [](const fs::path& staging, const DurableWriter& disk) {
      disk.write(staging / "maps.json", std::string_view("{\"new\": true}"), "maps.json");
      disk.write(staging / "preview.png", std::string_view("png"), "maps/preview.png");
    });
  });
  EXPECT_EQ(error.code(), StoreErrorCode::DiskFull);
  EXPECT_THAT(error.what(), HasSubstr("maps/preview.png"));
  EXPECT_THAT(hidden_folders(), IsEmpty());
  EXPECT_EQ(read_text(maps() / "maps.json"), "{\"old\": true}");
}

TEST_F(StoreMaps, TheFileSystemsOwnErrorsInTheMapsAreDiskFullToo) {
  // pipeline::write_maps writes past the seam: its std::system_error counts as well.
  const StoreError error = store_error_of([&] {
    store_->replace_maps(id_, [](const fs::path&, const DurableWriter&) {
      throw std::system_error(ENOSPC, std::generic_category(), "cannot write /x/maps/N.png");
    });
  });
  EXPECT_EQ(error.code(), StoreErrorCode::DiskFull);
  EXPECT_THAT(error.what(), HasSubstr("cannot store the maps of session " + id_));
  EXPECT_THAT(error.what(), Not(HasSubstr("/x/")));
  EXPECT_THAT(hidden_folders(), IsEmpty());
}

TEST_F(StoreMaps, RecoveryRemovesAStagingFolderACrashLeft) {
  create_directories(folder() / ".maps-staging/horizon");
  write_text(folder() / ".maps-staging/horizon/N.png", "half of the maps");
  store_.reset();
  store_ = SessionStore::open(dir_.path(), fakes_.options());
  EXPECT_THAT(hidden_folders(), IsEmpty());
  EXPECT_THAT(store_->recovery().removed_temporary,
              ::testing::Contains("sessions/" + id_ + "/.maps-staging"));
}

TEST_F(StoreMaps, RecoveryPutsBackMapsACrashHadSwappedOut) {
  create_directories(folder() / ".maps-replaced");
  write_text(folder() / ".maps-replaced/maps.json", "{}");
  store_.reset();
  store_ = SessionStore::open(dir_.path(), fakes_.options());
  EXPECT_EQ(read_text(maps() / "maps.json"), "{}");
  EXPECT_THAT(hidden_folders(), IsEmpty());
}

}  // namespace
}  // namespace horizon::daemon

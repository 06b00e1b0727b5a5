// The capture and resume jobs: the target under every lamp (and dark), each
// image stored as soon as it is taken, then the pipeline.

#include <opencv2/imgcodecs.hpp>

#include "horizon/daemon/store/ids.hpp"
#include "horizon/daemon/store/store_error.hpp"
#include "sequencer_job.hpp"

namespace horizon::daemon {

namespace {

// The images take this share of a capture's progress; the pipeline the rest.
constexpr double kImageShareOfCapture = 0.6;

const char* const kPlaceTarget = "place the target on the bench, then continue";

void warn_if_calibration_is_old(JobContext& job) {
  const std::string calibration_id = job.store().session(job.id()).calibration_id;
  if (calibration_id.empty()) {
    return;
  }
  const CalibrationInfo calibration = job.store().calibration(calibration_id);
  const std::chrono::seconds age = calibration.age(std::chrono::system_clock::now());
  if (age > job.settings().calibration_warn_age) {
    const long long hours = std::chrono::duration_cast<std::chrono::hours>(age).count();
    job.warn("calibration " + calibration_id + " is " + std::to_string(hours / 24) + " days " +
             std::to_string(hours % 24) +
             " hours old: it still works, but redo it soon (horizon calibrate)");
  }
}

void capture_targets(JobContext& job, const std::vector<std::string>& lamps,
                     const CapturedImage& dark, CapturedSet& set) {
  for (const std::string& lamp : lamps) {
    CapturedImage image = job.under_lamp(lamp, dark, "target under lamp " + lamp);
    job.store_image(ImageSlot::target(lamp), image);
    set.target.emplace(lamp, std::move(image.image));
  }
}

CapturedImage capture_dark(JobContext& job, CapturedSet& set) {
  CapturedImage dark = job.dark("dark frame of the target");
  job.store_image(ImageSlot::dark(), dark);
  set.dark = dark.image;
  return dark;
}

// The session's stored dark frame, for the lamp checks of the images still missing.
CapturedImage stored_dark(JobContext& job) {
  const pipeline::SessionManifest manifest = job.store().session_manifest(job.id());
  if (!manifest.dark) {
    throw StoreError(StoreErrorCode::Unreadable,
                     "session " + job.id() + " lists no dark frame to check the lamps against");
  }
  const std::filesystem::path file = job.store().session_folder(job.id()) / manifest.dark->file;
  CapturedImage dark;
  dark.image = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  if (dark.image.empty()) {
    throw StoreError(StoreErrorCode::Damaged, "cannot read the dark frame " + manifest.dark->file +
                                                  " of session " + job.id());
  }
  dark.mean = cv::mean(dark.image)[0] / (dark.image.depth() == CV_8U ? 255.0 : 65535.0);
  return dark;
}

}  // namespace

void run_capture(JobContext& job) {
  warn_if_calibration_is_old(job);
  const std::vector<std::string> lamps = standard_lamps(job.rig());
  job.plan_images(static_cast<int>(lamps.size()) + 1, kImageShareOfCapture);
  job.prompt("place_target", kPlaceTarget);
  CapturedSet set;
  const CapturedImage dark = capture_dark(job, set);
  capture_targets(job, lamps, dark, set);
  job.throw_if_cancelled();
  process_session(job, std::move(set));
}

void run_resume(JobContext& job) {
  const MissingImages missing = job.store().missing_images(job.id());
  if (missing.empty()) {
    // Every image is there (the pipeline failed before): process only.
    job.plan_images(0, 0.0);
    process_session(job, {});
    return;
  }
  if (!missing.white.empty() || missing.checkerboard) {
    throw StoreError(StoreErrorCode::Incomplete,
                     "session " + job.id() + " lacks " + missing.description() +
                         " of its calibration; start a new capture instead");
  }
  warn_if_calibration_is_old(job);
  job.plan_images(static_cast<int>(missing.target.size()) + (missing.dark ? 1 : 0),
                  kImageShareOfCapture);
  job.prompt("place_target", kPlaceTarget);
  CapturedSet set;
  const CapturedImage dark = missing.dark ? capture_dark(job, set) : stored_dark(job);
  capture_targets(job, missing.target, dark, set);
  job.throw_if_cancelled();
  process_session(job, std::move(set));
}

}  // namespace horizon::daemon

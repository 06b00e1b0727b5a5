// The calibration job: the white reference under every lamp (and dark), the
// checkerboard, the checks, then the set stored and made current.

#include "horizon/pipeline/geometry.hpp"
#include "sequencer_calibration_checks.hpp"
#include "sequencer_job.hpp"

namespace horizon::daemon {

namespace {

struct WhiteSet {
  CapturedImage dark;
  std::map<std::string, CapturedImage> white;  // by lamp
};

WhiteSet capture_white_reference(JobContext& job) {
  job.prompt("place_white_reference",
             "place the white reference flat on the target plane, then continue");
  WhiteSet set;
  set.dark = job.dark("dark frame of the white reference");
  job.store_image(ImageSlot::dark(), set.dark);
  for (const std::string& lamp : standard_lamps(job.rig())) {
    CapturedImage image = job.under_lamp(lamp, set.dark, "white reference under lamp " + lamp);
    job.store_image(ImageSlot::white(lamp), image);
    set.white.emplace(lamp, std::move(image));
  }
  return set;
}

CapturedImage capture_checkerboard(JobContext& job, const CapturedImage& dark) {
  job.prompt("place_checkerboard",
             "take the white reference away, place the checkerboard flat on the target plane, "
             "then continue");
  const std::string& lamp = job.settings().checkerboard_lamp;
  CapturedImage board = job.under_lamp(lamp, dark, "checkerboard under lamp " + lamp);
  job.store_image(ImageSlot::checkerboard(), board);
  return board;
}

}  // namespace

void run_calibration(JobContext& job) {
  job.plan_images(static_cast<int>(standard_lamps(job.rig()).size()) + 2, 1.0);
  const WhiteSet set = capture_white_reference(job);
  const CapturedImage board = capture_checkerboard(job, set.dark);
  std::map<std::string, const CapturedImage*> white;
  for (const auto& [lamp, image] : set.white) {
    white.emplace(lamp, &image);
  }
  const nlohmann::json checks =
      check_calibration({set.dark, white, board, job.rig().capture.checkerboard, job.settings()});
  job.drain_writes();
  job.throw_if_cancelled();
  job.store().complete_calibration(job.id(), checks);
  job.store().set_current_calibration(job.id());
  KeptCalibration& kept = job.calibration_images().emplace();
  kept.id = job.id();
  for (const auto& [lamp, image] : set.white) {
    kept.white.emplace(lamp, image.image);
  }
  kept.checkerboard = board.image;
}

}  // namespace horizon::daemon

// The end of a capture: the pipeline in process, the maps folder and its
// relit preview staged beside the session's maps/ and renamed into place (a
// reader never sees a half-written maps folder), then the session complete.

#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <system_error>

#include "horizon/daemon/store/store_error.hpp"
#include "horizon/pipeline/io/sha256.hpp"
#include "horizon/pipeline/relight.hpp"
#include "sequencer_job.hpp"

namespace horizon::daemon {

namespace {

namespace fs = std::filesystem;

constexpr const char* kPreviewFile = "preview.png";

// An image the store recorded, read back and checked against its sha256.
cv::Mat read_stored(const fs::path& folder, const pipeline::ImageRef& ref) {
  const fs::path file = folder / ref.file;
  // Named as in session.json: messages never carry the state directory's path.
  const std::string name = ref.file + " of session " + folder.filename().string();
  std::ifstream in(file, std::ios::binary);
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                         std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) {
    throw StoreError(StoreErrorCode::Damaged, "cannot read " + name);
  }
  if (pipeline::sha256_hex(bytes) != ref.sha256) {
    throw StoreError(StoreErrorCode::Damaged,
                     name + " no longer matches its sha256 in session.json");
  }
  cv::Mat image = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  if (image.empty()) {
    throw StoreError(StoreErrorCode::Damaged, name + " is not a readable image");
  }
  return image;
}

// The calibration's white references and checkerboard: kept in memory since
// the calibration (or the first capture after a restart), else read back from
// the session folder and kept for the next capture.
void calibration_images_of(JobContext& job, pipeline::Session& session) {
  const std::string calibration_id = job.store().session(job.id()).calibration_id;
  std::optional<KeptCalibration>& kept = job.calibration_images();
  const pipeline::SessionManifest& manifest = session.manifest;
  const auto& board = manifest.geometry.checkerboard;
  if (!kept || kept->id != calibration_id || calibration_id.empty() ||
      kept->white.size() != manifest.white.size() || kept->checkerboard.empty() != !board) {
    kept.reset();
    KeptCalibration read;
    read.id = calibration_id;
    for (const auto& [lamp, ref] : manifest.white) {
      read.white[lamp] = read_stored(session.folder, ref);
    }
    if (board) {
      read.checkerboard = read_stored(session.folder, {board->image, board->sha256});
    }
    kept = std::move(read);
  }
  // cv::Mat shares its pixels: nothing is copied, and the pipeline only reads them.
  session.images.white = kept->white;
  session.images.checkerboard = kept->checkerboard;
  if (calibration_id.empty()) {
    kept.reset();  // a session without a calibration id: nothing to key the images by
  }
}

// The session as the pipeline takes it: what this job captured from memory,
// the rest (the calibration's images, earlier targets) from the folder.
pipeline::Session session_of(JobContext& job, CapturedSet captured) {
  pipeline::Session session;
  session.folder = job.store().session_folder(job.id());
  session.manifest = job.store().session_manifest(job.id());
  const pipeline::SessionManifest& manifest = session.manifest;
  pipeline::SessionImages& images = session.images;
  calibration_images_of(job, session);
  for (const auto& [lamp, ref] : manifest.target) {
    const auto in_memory = captured.target.find(lamp);
    images.target[lamp] = in_memory != captured.target.end() ? std::move(in_memory->second)
                                                             : read_stored(session.folder, ref);
  }
  if (manifest.dark) {
    images.dark = !captured.dark.empty() ? std::move(captured.dark)
                                         : read_stored(session.folder, *manifest.dark);
  }
  return session;
}

void write_preview(const fs::path& folder, const pipeline::Maps& maps, const PreviewLight& preview,
                   const DurableWriter& disk, const std::string& session_id) {
  pipeline::RelightLight light;
  light.kind = pipeline::RelightLight::Kind::directional;
  light.azimuth_deg = preview.azimuth_deg;
  light.elevation_deg = preview.elevation_deg;
  const pipeline::RelitImage relit = pipeline::relight(maps, light);
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".png", pipeline::relit_to_16bit(relit.radiance), bytes)) {
    throw std::runtime_error("could not encode the relit preview as PNG");
  }
  disk.write(folder / kPreviewFile, bytes,
             std::string("maps/") + kPreviewFile + " of session " + session_id);
}

// The maps and the preview, staged by the store and swapped in whole: maps of
// an earlier run (a resume that re-processes) are replaced, and a failure
// (a full disk) leaves neither a half-written maps folder nor the staging one.
void write_maps_folder(JobContext& job, const pipeline::Maps& maps) {
  job.store().replace_maps(job.id(), [&](const fs::path& staging, const DurableWriter& disk) {
    pipeline::write_maps(staging, maps);
    write_preview(staging, maps, job.settings().preview, disk, job.id());
  });
}

}  // namespace

void process_session(JobContext& job, CapturedSet captured) {
  job.drain_writes();
  job.pipeline_progress("reading the session", 0.0);
  pipeline::Session session = session_of(job, std::move(captured));
  const pipeline::PipelineParams& params = job.settings().pipeline;
  pipeline::PipelineResult result;
  pipeline::Maps maps;
  try {
    result = pipeline::run_pipeline(session, params, [&](std::string_view stage, double fraction) {
      job.pipeline_progress(std::string(stage), fraction);
    });
    // The hash of the session.json the pipeline read, until the session is
    // complete (below).
    const std::string sha256 =
        pipeline::sha256_file(session.folder / pipeline::kSessionManifestFile);
    maps = pipeline::to_maps(result, session, params, sha256);
  } catch (const pipeline::PipelineError& error) {
    throw JobFailure("pipeline_failed",
                     "the pipeline could not process session " + job.id() + ": " + error.what());
  } catch (const cv::Exception& error) {
    throw JobFailure("pipeline_failed",
                     "the pipeline could not process session " + job.id() + ": " + error.err);
  }
  job.throw_if_cancelled();
  job.pipeline_progress("writing the maps", 1.0);
  try {
    write_maps_folder(job, maps);
  } catch (const pipeline::FormatError& error) {
    throw JobFailure("pipeline_failed",
                     "the maps of session " + job.id() + " could not be written: " + error.what());
  } catch (const std::invalid_argument& error) {
    throw JobFailure("pipeline_failed",
                     "the relit preview of session " + job.id() + " failed: " + error.what());
  }
  job.store().complete_session(job.id());
  // Completing rewrote session.json (its state); maps.json names the final
  // file, as `horizon process` on the finished folder would.
  maps.session_sha256 = pipeline::sha256_file(session.folder / pipeline::kSessionManifestFile);
  job.store().disk().run("maps/maps.json of session " + job.id(), 0, [&] {
    pipeline::write_maps_manifest(job.store().maps_folder(job.id()), maps);
  });
}

}  // namespace horizon::daemon

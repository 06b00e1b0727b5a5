#pragma once

// A capture session rendered on the simulated bench, as the pipeline reads it,
// with the bench's exact answer beside it. `horizon synth` writes it to disk;
// the pipeline's quality tests and `horizon eval` use it in memory.

#include <filesystem>
#include <memory>
#include <string>

#include "horizon/config/rig_config.hpp"
#include "horizon/drivers/sim_rig.hpp"
#include "horizon/pipeline/io/maps.hpp"
#include "horizon/pipeline/io/session.hpp"
#include "horizon/sim/ground_truth.hpp"
#include "horizon/sim/session_render.hpp"

namespace horizon::tools {

struct SyntheticCapture {
  drivers::SimRig rig;
  pipeline::Session session;  // manifest and images; folder empty until written
  sim::GroundTruth truth;
  // The scene's renderer, kept for the truth at lights the session did not
  // capture (Renderer::shade); its lamp shading is cached from the rendering.
  std::shared_ptr<const sim::Renderer> renderer;
};

// Renders white references, checkerboard, targets and dark frame of the rig's
// scene (or the overrides'), and the ground truth of the scene.
SyntheticCapture synthesize(const config::RigConfig& rig,
                            const drivers::SimRigOverrides& overrides = {},
                            const sim::SessionProgress& progress = {});

// The same for a sim rig already mapped from a config (a test may change its
// scene or optics first); `camera` supplies the session's response and black level.
SyntheticCapture synthesize(const drivers::SimRig& rig, const config::CameraConfig& camera,
                            const sim::SessionProgress& progress = {});

// A dome's capture (an import with --pick all): `count` more lights, in rings
// of eight at the azimuths between the compass ones (22.5, 67.5, ...) at 25
// and 50 degrees, then at the compass azimuths turned by 11.25 degrees at 38
// degrees, 400 mm from the centre, each image exposed as the rig's are; and
// every lamp, the rig's eight included, renamed L01, L02, ... as an import
// names them, in a horizon-session/2 manifest. The ground truth keeps the
// rig's eight. Throws std::invalid_argument for a count outside 1..24.
void add_dome_lights(SyntheticCapture& capture, int count);

// The capture as an imported dome capture without a card: the white
// references left out (a horizon-session/2 manifest, `white_reference`
// none), so the pipeline estimates each lamp's field from the targets.
void drop_white_reference(SyntheticCapture& capture);

// The session.json contents for a synthetic session of this rig.
pipeline::SessionManifest synthetic_manifest(const drivers::SimRig& rig,
                                             const config::CameraConfig& camera);

// The ground truth as a maps folder (DESIGN.md format), for file-to-file comparison.
pipeline::Maps truth_maps(const sim::GroundTruth& truth, const std::string& session_id,
                          const std::string& session_sha256);

// Writes the session folder and its ground truth in FOLDER/ground-truth/ (with
// the height and the true shadow masks per lamp beyond the maps format).
void write_synthetic_capture(const std::filesystem::path& folder, SyntheticCapture& capture);

}  // namespace horizon::tools

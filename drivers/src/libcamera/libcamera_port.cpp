// The thin adapter over libcamera: the only file that includes its headers.
// It turns the library's objects and signals into the plain values of
// still_camera_port.hpp; all decisions are taken by LibcameraCamera above it.

#include <libcamera/camera.h>
#include <libcamera/camera_manager.h>
#include <libcamera/color_space.h>
#include <libcamera/control_ids.h>
#include <libcamera/controls.h>
#include <libcamera/framebuffer.h>
#include <libcamera/framebuffer_allocator.h>
#include <libcamera/request.h>
#include <libcamera/stream.h>
#include <libcamera/version.h>
#include <sys/mman.h>

#include <array>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>

#include "horizon/drivers/hardware_fault.hpp"
#include "horizon/drivers/libcamera/still_camera_port.hpp"

// 0.1 made generateConfiguration take a span of roles; 0.5 added the
// ExposureTimeMode and AnalogueGainMode controls (control_ids.h of the newer
// versions also defines a LIBCAMERA_HAS_... macro for each control).
#define HORIZON_LIBCAMERA_AT_LEAST(major, minor) \
  (LIBCAMERA_VERSION_MAJOR > (major) ||          \
   (LIBCAMERA_VERSION_MAJOR == (major) && LIBCAMERA_VERSION_MINOR >= (minor)))
#if HORIZON_LIBCAMERA_AT_LEAST(0, 5) || \
    defined(LIBCAMERA_HAS_LIBCAMERA_VENDOR_CONTROLS_EXPOSURE_TIME_MODE)
#define HORIZON_LIBCAMERA_HAS_MODE_CONTROLS 1
#else
#define HORIZON_LIBCAMERA_HAS_MODE_CONTROLS 0
#endif

namespace horizon::drivers {

namespace {

namespace lc = ::libcamera;

std::string error_text(int rc) {
  return std::strerror(-rc);
}

// libcamera aborts when a process makes a second CameraManager, so every port
// shares one; it stops (and joins its thread) when the last port lets go.
std::shared_ptr<lc::CameraManager> shared_camera_manager() {
  static std::mutex mutex;
  static std::weak_ptr<lc::CameraManager> current;
  const std::lock_guard lock(mutex);
  if (auto manager = current.lock()) {
    return manager;
  }
  auto manager = std::make_shared<lc::CameraManager>();
  if (const int rc = manager->start(); rc < 0) {
    throw HardwareFault(FaultCode::DeviceNotFound,
                        "no camera found by libcamera: it could not start (" + error_text(rc) +
                            "); check that the camera is enabled and /dev/media* is readable");
  }
  current = manager;
  return manager;
}

lc::StreamRole to_libcamera(StreamRole role) {
  return role == StreamRole::Raw ? lc::StreamRole::Raw : lc::StreamRole::StillCapture;
}

double as_double(const lc::ControlValue& value) {
  switch (value.type()) {
    case lc::ControlTypeInteger32:
      return value.get<std::int32_t>();
    case lc::ControlTypeInteger64:
      return static_cast<double>(value.get<std::int64_t>());
    case lc::ControlTypeFloat:
      return value.get<float>();
    default:
      return 0.0;
  }
}

std::optional<ControlRange> range_of(const lc::ControlInfoMap& map, unsigned id) {
  const auto info = map.find(id);
  if (info == map.end()) {
    return std::nullopt;
  }
  return ControlRange{as_double(info->second.min()), as_double(info->second.max())};
}

struct MappedPlane {
  void* base = MAP_FAILED;
  std::size_t map_length = 0;
  std::size_t offset = 0;
  std::size_t length = 0;
};

class LibcameraStillCameraPort final : public StillCameraPort {
 public:
  LibcameraStillCameraPort() = default;
  ~LibcameraStillCameraPort() override;
  LibcameraStillCameraPort(const LibcameraStillCameraPort&) = delete;
  LibcameraStillCameraPort& operator=(const LibcameraStillCameraPort&) = delete;

  std::vector<std::string> camera_ids() override;
  void acquire(const std::string& id) override;
  CameraControlSupport controls() override;
  std::optional<StreamOffer> offer(StreamRole role) override;
  AppliedStream configure(const StreamChoice& choice) override;
  void start(const RequestControls& controls) override;
  void queue(int slot, const RequestControls& controls) override;
  WaitResult wait_completed(std::chrono::milliseconds timeout) override;
  void stop() override;
  void release() override;

 private:
  std::unique_ptr<lc::CameraConfiguration> generate(StreamRole role);
  void allocate_requests();
  void free_buffers();
  void fill(lc::ControlList& list, const RequestControls& controls) const;
  bool lists(unsigned id) const { return camera_->controls().count(id) > 0; }
  void on_request_completed(lc::Request* request);  // on libcamera's thread
  void on_disconnected();                           // on libcamera's thread
  std::string name() const { return "libcamera camera '" + id_ + "'"; }

  std::shared_ptr<lc::CameraManager> manager_;
  std::shared_ptr<lc::Camera> camera_;
  std::string id_;
  std::unique_ptr<lc::CameraConfiguration> config_;
  std::unique_ptr<lc::FrameBufferAllocator> allocator_;
  lc::Stream* stream_ = nullptr;
  std::vector<std::unique_ptr<lc::Request>> requests_;  // slot = index = cookie
  std::vector<MappedPlane> planes_;                     // first plane of each slot
  bool started_ = false;

  std::mutex mutex_;
  std::condition_variable completed_;
  std::deque<CompletedRequest> done_;
  bool disconnected_ = false;
};

LibcameraStillCameraPort::~LibcameraStillCameraPort() {
  try {
    release();
  } catch (...) {  // a destructor must not throw; release() already tried its best
  }
}

std::vector<std::string> LibcameraStillCameraPort::camera_ids() {
  if (!manager_) {
    manager_ = shared_camera_manager();
  }
  std::vector<std::string> ids;
  for (const std::shared_ptr<lc::Camera>& camera : manager_->cameras()) {
    ids.push_back(camera->id());
  }
  return ids;
}

void LibcameraStillCameraPort::acquire(const std::string& id) {
  if (!manager_) {
    manager_ = shared_camera_manager();
  }
  std::shared_ptr<lc::Camera> camera = manager_->get(id);
  if (!camera) {
    throw HardwareFault(FaultCode::DeviceNotFound, "libcamera has no camera '" + id + "'");
  }
  if (const int rc = camera->acquire(); rc < 0) {
    throw HardwareFault(FaultCode::DeviceBusy, "libcamera camera '" + id + "' is in use (" +
                                                   error_text(rc) +
                                                   "); stop the other program that holds it");
  }
  camera_ = std::move(camera);
  id_ = id;
  disconnected_ = false;
  camera_->requestCompleted.connect(this, &LibcameraStillCameraPort::on_request_completed);
  camera_->disconnected.connect(this, &LibcameraStillCameraPort::on_disconnected);
}

CameraControlSupport LibcameraStillCameraPort::controls() {
  const lc::ControlInfoMap& map = camera_->controls();
  CameraControlSupport support;
  support.exposure_time_us = range_of(map, lc::controls::EXPOSURE_TIME);
  support.analogue_gain = range_of(map, lc::controls::ANALOGUE_GAIN);
  support.ae_enable = lists(lc::controls::AE_ENABLE);
#if HORIZON_LIBCAMERA_HAS_MODE_CONTROLS
  support.exposure_time_mode = lists(lc::controls::EXPOSURE_TIME_MODE);
  support.analogue_gain_mode = lists(lc::controls::ANALOGUE_GAIN_MODE);
#endif
  support.awb_enable = lists(lc::controls::AWB_ENABLE);
  support.colour_gains = lists(lc::controls::COLOUR_GAINS);
  return support;
}

std::unique_ptr<lc::CameraConfiguration> LibcameraStillCameraPort::generate(StreamRole role) {
#if HORIZON_LIBCAMERA_AT_LEAST(0, 1)
  const std::array<lc::StreamRole, 1> roles{to_libcamera(role)};
#else
  const lc::StreamRoles roles{to_libcamera(role)};
#endif
  return camera_->generateConfiguration(roles);
}

std::optional<StreamOffer> LibcameraStillCameraPort::offer(StreamRole role) {
  const std::unique_ptr<lc::CameraConfiguration> config = generate(role);
  if (!config || config->empty()) {
    return std::nullopt;
  }
  const lc::StreamConfiguration& stream = config->at(0);
  StreamOffer offer;
  for (const lc::PixelFormat& format : stream.formats().pixelformats()) {
    offer.pixel_formats.push_back(format.toString());
  }
  offer.default_format = stream.pixelFormat.toString();
  offer.default_width = static_cast<int>(stream.size.width);
  offer.default_height = static_cast<int>(stream.size.height);
  return offer;
}

AppliedStream LibcameraStillCameraPort::configure(const StreamChoice& choice) {
  free_buffers();
  config_ = generate(choice.role);
  if (!config_ || config_->empty()) {
    return AppliedStream{};
  }
  lc::StreamConfiguration& stream = config_->at(0);
  stream.pixelFormat = lc::PixelFormat::fromString(choice.pixel_format);
  if (choice.width > 0 && choice.height > 0) {
    stream.size =
        lc::Size(static_cast<unsigned>(choice.width), static_cast<unsigned>(choice.height));
  }
  // A second buffer lets the sensor expose the next frame while one is
  // converted; no more, as full-size stills come out of the Pi's scarce CMA
  // memory (the StillCapture default there is a single buffer).
  stream.bufferCount = std::max(stream.bufferCount, 2U);
  const lc::CameraConfiguration::Status status = config_->validate();
  if (status == lc::CameraConfiguration::Invalid) {
    return AppliedStream{};
  }
  if (const int rc = camera_->configure(config_.get()); rc < 0) {
    throw HardwareFault(FaultCode::IoError,
                        "libcamera could not configure " + name() + " (" + error_text(rc) + ")");
  }
  stream_ = stream.stream();
  allocate_requests();
  AppliedStream applied;
  applied.status = status == lc::CameraConfiguration::Valid ? ConfigurationStatus::Valid
                                                            : ConfigurationStatus::Adjusted;
  applied.pixel_format = stream.pixelFormat.toString();
  applied.width = static_cast<int>(stream.size.width);
  applied.height = static_cast<int>(stream.size.height);
  applied.stride = static_cast<int>(stream.stride);
  applied.buffer_count = static_cast<int>(requests_.size());
  applied.full_range =
      !stream.colorSpace || stream.colorSpace->range == lc::ColorSpace::Range::Full;
  return applied;
}

void LibcameraStillCameraPort::allocate_requests() {
  allocator_ = std::make_unique<lc::FrameBufferAllocator>(camera_);
  if (const int rc = allocator_->allocate(stream_); rc < 0) {
    throw HardwareFault(FaultCode::IoError, "libcamera could not allocate buffers for " + name() +
                                                " (" + error_text(rc) + ")");
  }
  const auto& buffers = allocator_->buffers(stream_);
  for (std::size_t slot = 0; slot < buffers.size(); ++slot) {
    std::unique_ptr<lc::Request> request = camera_->createRequest(slot);
    if (!request || request->addBuffer(stream_, buffers[slot].get()) < 0) {
      throw HardwareFault(FaultCode::IoError, "libcamera could not make requests for " + name());
    }
    const lc::FrameBuffer::Plane& plane = buffers[slot]->planes().front();
    MappedPlane mapped;
    mapped.offset = plane.offset == lc::FrameBuffer::Plane::kInvalidOffset ? 0 : plane.offset;
    mapped.length = plane.length;
    mapped.map_length = mapped.offset + mapped.length;
    mapped.base = mmap(nullptr, mapped.map_length, PROT_READ, MAP_SHARED, plane.fd.get(), 0);
    if (mapped.base == MAP_FAILED) {
      throw HardwareFault(FaultCode::IoError, "could not map the buffers of " + name() + " (" +
                                                  std::strerror(errno) + ")");
    }
    planes_.push_back(mapped);
    requests_.push_back(std::move(request));
  }
}

void LibcameraStillCameraPort::free_buffers() {
  requests_.clear();  // before the buffers they point to
  for (const MappedPlane& plane : planes_) {
    munmap(plane.base, plane.map_length);
  }
  planes_.clear();
  allocator_.reset();
  config_.reset();
  stream_ = nullptr;
}

void LibcameraStillCameraPort::fill(lc::ControlList& list, const RequestControls& controls) const {
  if (lists(lc::controls::AE_ENABLE)) {
    list.set(lc::controls::AeEnable, controls.ae_enable);
  }
#if HORIZON_LIBCAMERA_HAS_MODE_CONTROLS
  if (controls.set_manual_modes && lists(lc::controls::EXPOSURE_TIME_MODE)) {
    list.set(lc::controls::ExposureTimeMode, lc::controls::ExposureTimeModeManual);
  }
  if (controls.set_manual_modes && lists(lc::controls::ANALOGUE_GAIN_MODE)) {
    list.set(lc::controls::AnalogueGainMode, lc::controls::AnalogueGainModeManual);
  }
#endif
  list.set(lc::controls::ExposureTime, controls.exposure_time_us);
  list.set(lc::controls::AnalogueGain, controls.analogue_gain);
  if (controls.set_awb_off && lists(lc::controls::AWB_ENABLE)) {
    list.set(lc::controls::AwbEnable, false);
  }
  if (controls.set_unit_colour_gains && lists(lc::controls::COLOUR_GAINS)) {
    list.set(lc::controls::ColourGains, {1.0F, 1.0F});
  }
}

void LibcameraStillCameraPort::start(const RequestControls& controls) {
  lc::ControlList list(camera_->controls());
  fill(list, controls);
  if (const int rc = camera_->start(&list); rc < 0) {
    throw HardwareFault(FaultCode::IoError,
                        "libcamera could not start " + name() + " (" + error_text(rc) + ")");
  }
  started_ = true;
}

void LibcameraStillCameraPort::queue(int slot, const RequestControls& controls) {
  lc::Request& request = *requests_.at(static_cast<std::size_t>(slot));
  request.reuse(lc::Request::ReuseBuffers);
  fill(request.controls(), controls);
  if (const int rc = camera_->queueRequest(&request); rc < 0) {
    throw HardwareFault(FaultCode::IoError, "libcamera could not queue a request to " + name() +
                                                " (" + error_text(rc) + ")");
  }
}

void LibcameraStillCameraPort::on_request_completed(lc::Request* request) {
  CompletedRequest done;
  done.completed_at = std::chrono::steady_clock::now();
  done.slot = static_cast<int>(request->cookie());
  done.outcome = request->status() == lc::Request::RequestCancelled ? RequestOutcome::Cancelled
                                                                    : RequestOutcome::Complete;
  if (const lc::FrameBuffer* buffer = request->findBuffer(stream_)) {
    const lc::FrameMetadata& frame = buffer->metadata();
    done.sequence = frame.sequence;
    if (frame.status == lc::FrameMetadata::FrameError) {
      done.outcome = RequestOutcome::BufferError;
    }
    const MappedPlane& plane = planes_.at(static_cast<std::size_t>(done.slot));
    std::size_t used = plane.length;
    if (!frame.planes().empty() && frame.planes()[0].bytesused > 0) {
      used = std::min<std::size_t>(used, frame.planes()[0].bytesused);
    }
    done.first_plane = {static_cast<const std::uint8_t*>(plane.base) + plane.offset, used};
  }
  const lc::ControlList& metadata = request->metadata();
  done.metadata.sensor_timestamp_ns = metadata.get(lc::controls::SensorTimestamp);
  done.metadata.exposure_time_us = metadata.get(lc::controls::ExposureTime);
  done.metadata.analogue_gain = metadata.get(lc::controls::AnalogueGain);
  done.metadata.frame_duration_us = metadata.get(lc::controls::FrameDuration);
  {
    const std::lock_guard lock(mutex_);
    done_.push_back(std::move(done));
  }
  completed_.notify_one();
}

void LibcameraStillCameraPort::on_disconnected() {
  {
    const std::lock_guard lock(mutex_);
    disconnected_ = true;
  }
  completed_.notify_all();
}

WaitResult LibcameraStillCameraPort::wait_completed(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  completed_.wait_for(lock, timeout, [this] { return !done_.empty() || disconnected_; });
  WaitResult result;
  if (!done_.empty()) {
    result.kind = WaitResult::Kind::Completed;
    result.request = std::move(done_.front());
    done_.pop_front();
  } else if (disconnected_) {
    result.kind = WaitResult::Kind::Disconnected;
  }
  return result;
}

void LibcameraStillCameraPort::stop() {
  if (started_) {
    started_ = false;
    camera_->stop();  // completes the pending requests as cancelled
  }
  const std::lock_guard lock(mutex_);
  done_.clear();
}

void LibcameraStillCameraPort::release() {
  if (!camera_) {
    manager_.reset();
    return;
  }
  stop();
  free_buffers();
  camera_->requestCompleted.disconnect(this);
  camera_->disconnected.disconnect(this);
  camera_->release();
  camera_.reset();
  manager_.reset();
}

}  // namespace

std::unique_ptr<StillCameraPort> make_libcamera_still_camera_port() {
  return std::make_unique<LibcameraStillCameraPort>();
}

}  // namespace horizon::drivers

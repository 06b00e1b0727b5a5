// The end of every job: lamps off, the images taken so far recorded, the
// failure (or cancel) recorded in the store, then the events and the slot free.

#include <spdlog/spdlog.h>

#include "horizon/daemon/store/store_error.hpp"
#include "sequencer_impl.hpp"
#include "sequencer_job.hpp"

namespace horizon::daemon {

namespace {

// The API documents "disk_full" for a full disk and "store_failed" for every
// other way the store refused an image mid-job.
std::string failure_code_of(const StoreError& error) {
  return error.code() == StoreErrorCode::DiskFull ? "disk_full" : "store_failed";
}

nlohmann::json failure_json(const std::optional<Failure>& failure) {
  if (!failure) {
    return nullptr;
  }
  return {{"code", failure->code}, {"message", failure->message}};
}

struct JobEnding {
  std::optional<Failure> failure;
  nlohmann::json checks = nlohmann::json::object();
  std::chrono::steady_clock::time_point when;  // the store met the failure, or it was caught
};

template <typename Job>
JobEnding run_catching(Job&& job) {
  JobEnding ending;
  try {
    job();
    return ending;
  } catch (const CaptureFault& fault) {
    ending.failure = Failure{fault.code(), fault.what()};
  } catch (const JobFailure& failure) {
    ending.failure = Failure{failure.code(), failure.what()};
    ending.checks = failure.checks();
  } catch (const StoreError& error) {
    ending.failure = Failure{failure_code_of(error), error.what()};
    ending.when = error.when();
    return ending;
  } catch (const std::exception& error) {
    ending.failure = Failure{"internal", std::string("the sequencer failed: ") + error.what()};
  } catch (...) {
    ending.failure = Failure{"internal", "the sequencer failed with an unknown exception"};
  }
  ending.when = std::chrono::steady_clock::now();
  return ending;
}

// What the technician does about a full disk, after what could not be written.
void add_disk_full_advice(Failure& failure, const QueuedJob& job) {
  if (failure.code != "disk_full") {
    return;
  }
  failure.message += "; free some space (delete old sessions), then ";
  failure.message += job.kind == JobKind::Calibration
                         ? std::string("calibrate again")
                         : "resume the session: horizon resume " + job.id +
                               " (it captures only the images still missing)";
}

}  // namespace

void SequencerCore::run_job(const QueuedJob& job) {
  JobContext context(*this, job);
  JobEnding ending = run_catching([&] {
    for (const std::string& warning : parts.ledger.warnings()) {
      warn(warning);
    }
    context.throw_if_cancelled();
    switch (job.kind) {
      case JobKind::Calibration:
        run_calibration(context);
        break;
      case JobKind::Capture:
        run_capture(context);
        break;
      case JobKind::Resume:
        run_resume(context);
        break;
    }
  });
  all_lamps_off(parts.guard);
  // The images taken before a failure or a cancel are recorded before the
  // session is marked; a failed write is the job's failure if it had none,
  // or if it came first (a full disk fails the image, then the lamp ledger).
  const JobEnding writes = run_catching([&] { context.drain_writes(); });
  const auto write_failed_at = context.write_failed_at();
  if (!ending.failure || (write_failed_at && *write_failed_at < ending.when)) {
    ending = writes;
  }
  if (ending.failure && job.stop.stop_requested()) {
    // Whatever the job met on its way out, the operator's cancel is the cause.
    ending.failure = Failure{"cancelled", "cancelled by the operator; every lamp is off"};
  }
  std::string state = kComplete;
  if (ending.failure) {
    add_disk_full_advice(*ending.failure, job);
    const bool interrupt = ending.failure->code == "cancelled" && job.kind != JobKind::Calibration;
    state = interrupt ? kInterrupted : kFailed;
    try {
      if (job.kind == JobKind::Calibration) {
        parts.store.fail_calibration(job.id, *ending.failure, ending.checks);
      } else if (interrupt) {
        parts.store.interrupt_session(job.id);
      } else {
        parts.store.fail_session(job.id, *ending.failure);
      }
    } catch (const std::exception& error) {
      // The store keeps a record it could not write (a full disk) in memory,
      // reports it as it is and writes it once there is room: the session is
      // not left `capturing`.
      spdlog::error("sequencer: could not record the end of {} {}: {}", job_kind_name(job.kind),
                    job.id, error.what());
    }
  }
  end(job, state, ending.failure, context.lamp());
}

void SequencerCore::end(const QueuedJob& job, const std::string& state,
                        const std::optional<Failure>& failure, const std::string& lamp) {
  if (failure && failure->code != "cancelled") {
    spdlog::error("sequencer: {} {} failed ({}): {}", job_kind_name(job.kind), job.id,
                  failure->code, failure->message);
    parts.events.publish("fault",
                         {{"code", failure->code}, {"message", failure->message}, {"lamp", lamp}});
  }
  // Published before the slot is free, so whoever saw the job end (wait_idle)
  // has its events too.
  SequencerStatus idle;
  idle.last_job = SequencerStatus::LastJob{job.kind, job.id, state, failure};
  {
    // From here on a start waits for the slot instead of refusing as busy: a
    // client that starts its next job on job_done must not be told "busy".
    const std::lock_guard lock(mutex_);
    ending_ = true;
  }
  parts.events.publish("job_done", {{"job", job_kind_name(job.kind)},
                                    {"id", job.id},
                                    {"state", state},
                                    {"failure", failure_json(failure)}});
  publish_state(idle);
  {
    const std::lock_guard lock(mutex_);
    status_ = idle;
    claimed_ = false;
    ending_ = false;
  }
  changed_.notify_all();
}

}  // namespace horizon::daemon

#include "horizon/drivers/usb_hid/dcttech_relay_bank.hpp"

#include <spdlog/spdlog.h>

#include <mutex>
#include <stdexcept>
#include <utility>

#include "board_faults.hpp"
#include "board_finder.hpp"
#include "dcttech_protocol.hpp"
#include "horizon/drivers/hardware_fault.hpp"
#include "relay_names.hpp"

namespace horizon::drivers::usb_hid {

namespace {

constexpr int kReportLength = static_cast<int>(dcttech::kReportSize);
constexpr const char* kAllOffVerified = "every relay was switched off and reads off";

std::uint8_t bit_of(int relay) {
  return static_cast<std::uint8_t>(1U << (relay - 1));
}

class DcttechRelayBank final : public RelayBank {
 public:
  DcttechRelayBank(std::unique_ptr<UsbBus> bus, FoundBoard board)
      : bus_(std::move(bus)), board_(std::move(board)) {
    if (board_.relays_on != 0) {
      spdlog::warn("{}: found {} on; switching every relay off", board_label(),
                   relays_on_list(board_.relays_on, board_.relay_count));
    }
    switch_all_off();
  }

  ~DcttechRelayBank() override {
    if (!gone_) {
      leave_all_off();
    }
  }

  DcttechRelayBank(const DcttechRelayBank&) = delete;
  DcttechRelayBank& operator=(const DcttechRelayBank&) = delete;

  int channel_count() const override { return board_.relay_count; }

  void set(int channel, bool on) override {
    if (channel < 0 || channel >= board_.relay_count) {
      throw std::out_of_range("relay channel " + std::to_string(channel) + " of a " +
                              board_.product + " (channels 0.." +
                              std::to_string(board_.relay_count - 1) + ")");
    }
    const std::lock_guard lock(mutex_);
    const int relay = channel + 1;
    const std::string action = "switching " + relay_name(relay) + (on ? " on" : " off");
    send(on ? dcttech::switch_on_command(relay) : dcttech::switch_off_command(relay), action);
    verify(on ? expected_ | bit_of(relay) : expected_ & ~bit_of(relay), action);
  }

  void all_off() override {
    const std::lock_guard lock(mutex_);
    switch_all_off();
  }

  std::optional<std::vector<bool>> read_back() override {
    const std::lock_guard lock(mutex_);
    const std::uint8_t reported = read_relays("reading the relays back");
    std::vector<bool> state(static_cast<std::size_t>(board_.relay_count));
    for (int relay = 1; relay <= board_.relay_count; ++relay) {
      state[static_cast<std::size_t>(relay - 1)] = (reported & bit_of(relay)) != 0;
    }
    return state;
  }

  std::string describe() const override {
    return "USB HID relay board " + board_.product + " serial " + board_.serial + " at " +
           usb_location(board_.connection.device()) + " (" + std::to_string(board_.relay_count) +
           " channels)";
  }

 private:
  std::string board_label() const { return "the USB relay board (serial " + board_.serial + ")"; }
  UsbHandle handle() const { return board_.connection.handle(); }

  std::uint8_t relay_mask() const {
    return static_cast<std::uint8_t>((1U << board_.relay_count) - 1U);
  }

  void switch_all_off() {
    const std::string action = "switching every relay off";
    send(dcttech::all_off_command(), action);
    verify(0, action);
  }

  void send(const dcttech::Report& command, const std::string& action) {
    throw_if_gone();
    const int length = dcttech::send_command(*bus_, handle(), command);
    if (length != kReportLength) {
      fail(length, action);
    }
  }

  std::uint8_t read_relays(const std::string& action) {
    throw_if_gone();
    dcttech::Report report{};
    const int length = dcttech::read_state(*bus_, handle(), report);
    if (length != kReportLength) {
      fail(length, action);
    }
    return dcttech::parse_state(report).relays_on & relay_mask();
  }

  // Every switch is read back: a relay board that does not do what it was told
  // must not be believed about the lamps.
  void verify(std::uint8_t expected, const std::string& action) {
    const std::uint8_t reported = read_relays(action);
    if (reported == expected) {
      expected_ = expected;
      return;
    }
    const std::string mismatch = mismatch_sentence(expected, reported, board_.relay_count);
    const std::string outcome = attempt_all_off();
    throw HardwareFault(FaultCode::ReadBackMismatch,
                        board_label() + ": after " + action + ", " + mismatch +
                            " (relays on: " + relays_on_list(reported, board_.relay_count) + "); " +
                            outcome + "; replug the board, and replace it if this happens again");
  }

  // Sends all-off and reads it back without throwing, for the paths that are
  // already reporting a fault or cannot throw. Returns what happened, in words.
  std::string attempt_all_off() {
    expected_ = 0;
    dcttech::Report report{};
    const int sent = dcttech::send_command(*bus_, handle(), dcttech::all_off_command());
    const int read = sent == kReportLength ? dcttech::read_state(*bus_, handle(), report) : sent;
    if (read != kReportLength) {
      gone_ = gone_ || means_board_gone(read);
      return "switching every relay off failed (" +
             (read < 0 ? usb_status_name(read) : std::to_string(read) + " bytes") +
             "), so unplug the board to be sure the lamps are off";
    }
    const std::uint8_t still_on = dcttech::parse_state(report).relays_on & relay_mask();
    if (still_on != 0) {
      return "after switching every relay off the board still reports " +
             relays_on_list(still_on, board_.relay_count) +
             " on, so unplug the board to be sure the lamps are off";
    }
    return kAllOffVerified;
  }

  void throw_if_gone() const {
    if (gone_) {
      throw gone_earlier_fault(board_label());
    }
  }

  [[noreturn]] void fail(int status, const std::string& action) {
    gone_ = means_board_gone(status);
    throw transfer_fault(board_label(), status, action);
  }

  // The destructor's all-off: logged, never thrown.
  void leave_all_off() {
    if (const std::string outcome = attempt_all_off(); outcome != kAllOffVerified) {
      spdlog::error("{} on closing: {}", board_label(), outcome);
    }
  }

  std::unique_ptr<UsbBus> bus_;  // declared first: the connection is released before the bus
  FoundBoard board_;
  std::mutex mutex_;
  std::uint8_t expected_ = 0;  // the relays this bank has switched on
  bool gone_ = false;
};

}  // namespace

std::unique_ptr<RelayBank> open_dcttech_relay_bank(const config::UsbHidRelays& config,
                                                   std::unique_ptr<UsbBus> bus) {
  FoundBoard board = find_board(*bus, config);
  return std::make_unique<DcttechRelayBank>(std::move(bus), std::move(board));
}

}  // namespace horizon::drivers::usb_hid

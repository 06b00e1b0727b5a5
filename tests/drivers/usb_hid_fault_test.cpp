// The USB HID relay backend when the board misbehaves: a read-back that
// disagrees (a stuck or welded relay), an unplug or dying link mid-session, a
// hung firmware. Each must be reported in the technician's words, and leave
// every relay off where the board still listens.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "fakes/fake_usb.hpp"
#include "fakes/fake_usb_log.hpp"
#include "horizon/drivers/hardware_fault.hpp"
#include "horizon/drivers/usb_hid/dcttech_relay_bank.hpp"

namespace horizon::drivers::usb_hid {
namespace {

using fakes::FakeUsb;
using fakes::FakeUsbDevice;
using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::ElementsAreArray;
using ::testing::HasSubstr;
using ::testing::Not;
namespace expect = fakes::expect;

const config::UsbHidRelays kEightRelays{"", 8};

// The transfers of opening a bank on a lone board: its serial read, all off, read back.
constexpr int kOpeningTransfers = 3;

template <typename Action>
HardwareFault fault_of(Action&& action) {
  try {
    action();
  } catch (const HardwareFault& fault) {
    return fault;
  }
  ADD_FAILURE() << "no HardwareFault";
  return HardwareFault(FaultCode::IoError, "none");
}

TEST(UsbHidFaults, ARelayThatDoesNotSwitchOnIsAReadBackMismatchNamingIt) {
  FakeUsb usb;
  FakeUsbDevice& board = usb.add_relay_board("ABCDE");
  board.stuck_off = 0b100;  // relay 3 never closes
  const auto bank = open_dcttech_relay_bank(kEightRelays, usb.bus());
  bank->set(0, true);
  usb.clear_calls();
  const HardwareFault fault = fault_of([&] { bank->set(2, true); });
  EXPECT_EQ(fault.code(), FaultCode::ReadBackMismatch);
  EXPECT_THAT(fault.what(),
              AllOf(HasSubstr("the USB relay board (serial ABCDE)"),
                    HasSubstr("after switching relay 3 (channel 2) on"),
                    HasSubstr("relay 3 (channel 2) should be on but the board reports it off"),
                    HasSubstr("relays on: relay 1"),
                    HasSubstr("every relay was switched off and reads off")));
  // The mismatch switches everything off, relay 1 included, and checks.
  EXPECT_THAT(
      usb.calls(),
      ElementsAreArray(expect::sequence(
          {{expect::set_report("1-1", "ff 03 00 00 00 00 00 00"), expect::get_report("1-1")},
           expect::all_off("1-1")})));
  EXPECT_EQ(board.relays_on, 0);
}

TEST(UsbHidFaults, AWeldedRelayFailsTheOpeningAllOffAndTheBoardIsReleased) {
  FakeUsb usb;
  FakeUsbDevice& board = usb.add_relay_board("ABCDE");
  board.stuck_on = 0b10;
  board.relays_on = 0b10;
  const HardwareFault fault = fault_of([&] { open_dcttech_relay_bank(kEightRelays, usb.bus()); });
  EXPECT_EQ(fault.code(), FaultCode::ReadBackMismatch);
  EXPECT_THAT(fault.what(),
              AllOf(HasSubstr("after switching every relay off"),
                    HasSubstr("relay 2 (channel 1) should be off but the board reports it on"),
                    HasSubstr("still reports relay 2 on, so unplug the board")));
  EXPECT_THAT(usb.calls(),
              ElementsAreArray(expect::sequence({{expect::find()},
                                                 expect::probe("1-1"),
                                                 expect::all_off("1-1"),
                                                 expect::all_off("1-1"),
                                                 {expect::release("1-1"), expect::close("1-1")}})));
  EXPECT_FALSE(board.claimed);
  EXPECT_EQ(board.open_handles, 0);
}

TEST(UsbHidFaults, ARelayThatSwitchesItselfOnIsNamedToo) {
  FakeUsb usb;
  FakeUsbDevice& board = usb.add_relay_board("ABCDE");
  const auto bank = open_dcttech_relay_bank(kEightRelays, usb.bus());
  board.stuck_on = 0b1000'0000;  // relay 8 welds when relay 1 is switched
  const HardwareFault fault = fault_of([&] { bank->set(0, true); });
  EXPECT_EQ(fault.code(), FaultCode::ReadBackMismatch);
  EXPECT_THAT(
      fault.what(),
      AllOf(HasSubstr("relay 8 (channel 7) should be off but the board reports it on"),
            Not(HasSubstr("relay 1 (channel 0) should")), HasSubstr("relays on: relays 1, 8")));
}

TEST(UsbHidFaults, DestructionWithAWeldedRelayLogsItAndStillReleasesTheBoard) {
  FakeUsb usb;
  FakeUsbDevice& board = usb.add_relay_board("ABCDE");
  auto bank = open_dcttech_relay_bank(kEightRelays, usb.bus());
  board.stuck_on = 0b1;
  usb.clear_calls();
  bank.reset();  // must not throw
  EXPECT_THAT(usb.calls(),
              ElementsAreArray(expect::sequence(
                  {expect::all_off("1-1"), {expect::release("1-1"), expect::close("1-1")}})));
  EXPECT_FALSE(board.claimed);
  EXPECT_EQ(board.open_handles, 0);
}

class UsbHidUnplug : public ::testing::TestWithParam<int> {};

TEST_P(UsbHidUnplug, MidSessionIsDeviceGoneInTheTechniciansWords) {
  FakeUsb usb;
  FakeUsbDevice& board = usb.add_relay_board("ABCDE");
  board.fails_after_transfers = kOpeningTransfers;
  board.failure_status = GetParam();
  const auto bank = open_dcttech_relay_bank(kEightRelays, usb.bus());
  usb.clear_calls();
  const HardwareFault fault = fault_of([&] { bank->set(4, true); });
  EXPECT_EQ(fault.code(), FaultCode::DeviceGone);
  EXPECT_THAT(fault.what(),
              AllOf(HasSubstr("the USB relay board (serial ABCDE) disappeared from the USB bus"),
                    HasSubstr("while switching relay 5 (channel 4) on"),
                    HasSubstr(usb_status_name(GetParam())),
                    HasSubstr("its relays drop with USB power, so the lamps are off"),
                    HasSubstr("check the cable")));
  EXPECT_THAT(usb.calls(),
              ElementsAre(expect::failing(expect::set_report("1-1", "ff 05 00 00 00 00 00 00"),
                                          usb_status_name(GetParam()))));
}

TEST_P(UsbHidUnplug, AfterwardsEveryCallIsDeviceGoneWithoutTouchingTheBus) {
  FakeUsb usb;
  FakeUsbDevice& board = usb.add_relay_board("ABCDE");
  board.fails_after_transfers = kOpeningTransfers;
  board.failure_status = GetParam();
  auto bank = open_dcttech_relay_bank(kEightRelays, usb.bus());
  EXPECT_THROW(bank->set(4, true), HardwareFault);
  usb.clear_calls();
  EXPECT_EQ(fault_of([&] { bank->set(4, false); }).code(), FaultCode::DeviceGone);
  EXPECT_EQ(fault_of([&] { bank->all_off(); }).code(), FaultCode::DeviceGone);
  EXPECT_EQ(fault_of([&] { bank->read_back(); }).code(), FaultCode::DeviceGone);
  EXPECT_TRUE(usb.calls().empty());
  // Destruction sends nothing to a board that is gone, but still frees the handle.
  bank.reset();
  ASSERT_EQ(usb.calls().size(), 2U);
  EXPECT_THAT(usb.calls()[0], HasSubstr("release 1-1 #0"));
  EXPECT_EQ(usb.calls()[1], expect::close("1-1"));
  EXPECT_EQ(board.open_handles, 0);
}

INSTANTIATE_TEST_SUITE_P(UsbHid, UsbHidUnplug,
                         ::testing::Values(usb_status::kNoDevice, usb_status::kIo,
                                           usb_status::kPipe),
                         [](const auto& param_info) {
                           return usb_status_name(param_info.param).substr(13);
                         });

TEST(UsbHidFaults, AnUnplugDuringTheReadBackIsDeviceGoneToo) {
  FakeUsb usb;
  FakeUsbDevice& board = usb.add_relay_board("ABCDE");
  board.fails_after_transfers = kOpeningTransfers + 1;  // the switch gets through
  const auto bank = open_dcttech_relay_bank(kEightRelays, usb.bus());
  usb.clear_calls();
  const HardwareFault fault = fault_of([&] { bank->set(0, true); });
  EXPECT_EQ(fault.code(), FaultCode::DeviceGone);
  EXPECT_THAT(fault.what(), HasSubstr("while switching relay 1 (channel 0) on"));
  EXPECT_THAT(usb.calls(),
              ElementsAre(expect::set_report("1-1", "ff 01 00 00 00 00 00 00"),
                          expect::failing(expect::get_report("1-1"), "LIBUSB_ERROR_NO_DEVICE")));
}

TEST(UsbHidFaults, AnIoErrorSaysToUnplugABoardThatMayStillBePowered) {
  FakeUsb usb;
  FakeUsbDevice& board = usb.add_relay_board("ABCDE");
  board.fails_after_transfers = kOpeningTransfers;
  board.failure_status = usb_status::kIo;
  const auto bank = open_dcttech_relay_bank(kEightRelays, usb.bus());
  EXPECT_THAT(fault_of([&] { bank->set(0, true); }).what(),
              HasSubstr("if it is still plugged in, unplug it"));
}

TEST(UsbHidFaults, AnUnplugWhileOpeningIsDeviceGoneAndReleasesTheBoard) {
  FakeUsb usb;
  FakeUsbDevice& board = usb.add_relay_board("ABCDE");
  board.fails_after_transfers = 1;  // the serial is read, then it is gone
  const HardwareFault fault = fault_of([&] { open_dcttech_relay_bank(kEightRelays, usb.bus()); });
  EXPECT_EQ(fault.code(), FaultCode::DeviceGone);
  EXPECT_THAT(fault.what(), HasSubstr("while switching every relay off"));
  EXPECT_EQ(usb.calls().back(), expect::close("1-1"));
  EXPECT_EQ(board.open_handles, 0);
}

TEST(UsbHidFaults, AHungBoardIsAnIoErrorNamingTheTimeout) {
  FakeUsb usb;
  FakeUsbDevice& board = usb.add_relay_board("ABCDE");
  board.fails_after_transfers = kOpeningTransfers;
  board.failure_status = usb_status::kTimeout;
  const auto bank = open_dcttech_relay_bank(kEightRelays, usb.bus());
  const HardwareFault fault = fault_of([&] { bank->set(1, true); });
  EXPECT_EQ(fault.code(), FaultCode::IoError);
  EXPECT_THAT(
      fault.what(),
      AllOf(HasSubstr("did not answer within 1000 ms while switching relay 2 (channel 1) on"),
            HasSubstr("unplug the board to switch the lamps off")));
}

}  // namespace
}  // namespace horizon::drivers::usb_hid

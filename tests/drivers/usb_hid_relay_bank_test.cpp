// The dcttech USB HID relay backend against an emulated board: the exact
// transfers of construction, switching, read-back and destruction.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>

#include "fakes/fake_usb.hpp"
#include "fakes/fake_usb_log.hpp"
#include "horizon/drivers/usb_hid/dcttech_relay_bank.hpp"

namespace horizon::drivers::usb_hid {
namespace {

using fakes::FakeUsb;
using fakes::FakeUsbDevice;
using ::testing::ElementsAre;
using ::testing::ElementsAreArray;
namespace expect = fakes::expect;

config::UsbHidRelays relays(const std::string& serial = "", int channels = 8) {
  return config::UsbHidRelays{serial, channels};
}

TEST(UsbHidRelayBank, ConstructionClaimsTheBoardAndSwitchesEverythingOffVerified) {
  FakeUsb usb;
  FakeUsbDevice& board = usb.add_relay_board("ABCDE");
  board.relays_on = 0x05;  // left on by a run that crashed
  const auto bank = open_dcttech_relay_bank(relays(), usb.bus());
  EXPECT_THAT(usb.calls(), ElementsAreArray(expect::sequence(
                               {{expect::find()}, expect::probe("1-1"), expect::all_off("1-1")})));
  EXPECT_EQ(board.relays_on, 0);
  EXPECT_TRUE(board.claimed);
  EXPECT_EQ(bank->channel_count(), 8);
}

TEST(UsbHidRelayBank, AutoDetachesTheKernelDriverBeforeClaimingAndRebindsItAfter) {
  FakeUsb usb;
  FakeUsbDevice& board = usb.add_relay_board("ABCDE");
  ASSERT_TRUE(board.kernel_driver_attached);  // usbhid owns every HID device on Linux
  auto bank = open_dcttech_relay_bank(relays(), usb.bus());
  EXPECT_TRUE(board.auto_detach);
  EXPECT_FALSE(board.kernel_driver_attached);
  bank.reset();
  EXPECT_TRUE(board.kernel_driver_attached);
}

TEST(UsbHidRelayBank, SwitchingOnSendsTheOneBasedRelayThenReadsBack) {
  FakeUsb usb;
  FakeUsbDevice& board = usb.add_relay_board("ABCDE");
  const auto bank = open_dcttech_relay_bank(relays(), usb.bus());
  usb.clear_calls();
  bank->set(2, true);
  EXPECT_THAT(usb.calls(), ElementsAre(expect::set_report("1-1", "ff 03 00 00 00 00 00 00"),
                                       expect::get_report("1-1")));
  EXPECT_EQ(board.relays_on, 0b100);
}

TEST(UsbHidRelayBank, SwitchingOffSendsFdThenReadsBack) {
  FakeUsb usb;
  FakeUsbDevice& board = usb.add_relay_board("ABCDE");
  const auto bank = open_dcttech_relay_bank(relays(), usb.bus());
  bank->set(2, true);
  usb.clear_calls();
  bank->set(2, false);
  EXPECT_THAT(usb.calls(), ElementsAre(expect::set_report("1-1", "fd 03 00 00 00 00 00 00"),
                                       expect::get_report("1-1")));
  EXPECT_EQ(board.relays_on, 0);
}

TEST(UsbHidRelayBank, FirstAndLastChannelsAreRelaysOneAndEight) {
  FakeUsb usb;
  FakeUsbDevice& board = usb.add_relay_board("ABCDE");
  const auto bank = open_dcttech_relay_bank(relays(), usb.bus());
  usb.clear_calls();
  bank->set(0, true);
  bank->set(7, true);
  EXPECT_THAT(
      usb.calls(),
      ElementsAre(expect::set_report("1-1", "ff 01 00 00 00 00 00 00"), expect::get_report("1-1"),
                  expect::set_report("1-1", "ff 08 00 00 00 00 00 00"), expect::get_report("1-1")));
  EXPECT_EQ(board.relays_on, 0x81);
}

TEST(UsbHidRelayBank, ReadBackIsTheBoardsStateByte) {
  FakeUsb usb;
  usb.add_relay_board("ABCDE");
  const auto bank = open_dcttech_relay_bank(relays(), usb.bus());
  bank->set(1, true);
  bank->set(6, true);
  usb.clear_calls();
  const auto state = bank->read_back();
  ASSERT_TRUE(state.has_value());
  EXPECT_THAT(*state, ElementsAre(false, true, false, false, false, false, true, false));
  EXPECT_THAT(usb.calls(), ElementsAre(expect::get_report("1-1")));
}

TEST(UsbHidRelayBank, AllOffSendsFcThenReadsBack) {
  FakeUsb usb;
  FakeUsbDevice& board = usb.add_relay_board("ABCDE");
  const auto bank = open_dcttech_relay_bank(relays(), usb.bus());
  bank->set(3, true);
  bank->set(5, true);
  usb.clear_calls();
  bank->all_off();
  EXPECT_THAT(usb.calls(), ElementsAreArray(expect::all_off("1-1")));
  EXPECT_EQ(board.relays_on, 0);
}

TEST(UsbHidRelayBank, DestructionSwitchesAllOffThenReleasesAndCloses) {
  FakeUsb usb;
  FakeUsbDevice& board = usb.add_relay_board("ABCDE");
  auto bank = open_dcttech_relay_bank(relays(), usb.bus());
  bank->set(4, true);
  usb.clear_calls();
  bank.reset();
  EXPECT_THAT(usb.calls(),
              ElementsAreArray(expect::sequence(
                  {expect::all_off("1-1"), {expect::release("1-1"), expect::close("1-1")}})));
  EXPECT_EQ(board.relays_on, 0);
  EXPECT_FALSE(board.claimed);
  EXPECT_FALSE(board.closed_while_claimed);
  EXPECT_EQ(board.open_handles, 0);
}

TEST(UsbHidRelayBank, AChannelBeyondTheBoardIsAProgrammingErrorAndSendsNothing) {
  FakeUsb usb;
  usb.add_relay_board("ABCDE");
  const auto bank = open_dcttech_relay_bank(relays(), usb.bus());
  usb.clear_calls();
  EXPECT_THROW(bank->set(8, true), std::out_of_range);
  EXPECT_THROW(bank->set(-1, true), std::out_of_range);
  EXPECT_TRUE(usb.calls().empty());
}

TEST(UsbHidRelayBank, AFourRelayBoardHasFourChannels) {
  FakeUsb usb;
  FakeUsbDevice& board = usb.add_relay_board("QWERT", 4);
  const auto bank = open_dcttech_relay_bank(relays("", 4), usb.bus());
  EXPECT_EQ(bank->channel_count(), 4);
  usb.clear_calls();
  bank->set(3, true);
  EXPECT_THAT(usb.calls(), ElementsAre(expect::set_report("1-1", "ff 04 00 00 00 00 00 00"),
                                       expect::get_report("1-1")));
  EXPECT_EQ(board.relays_on, 0b1000);
  EXPECT_THAT(*bank->read_back(), ElementsAre(false, false, false, true));
}

TEST(UsbHidRelayBank, DescribesTheBoardByProductSerialAndPlace) {
  FakeUsb usb;
  usb.add_relay_board("ABCDE");
  const auto bank = open_dcttech_relay_bank(relays(), usb.bus());
  EXPECT_EQ(bank->describe(),
            "USB HID relay board USBRelay8 serial ABCDE at bus 1 port 1 "
            "(8 channels)");
}

}  // namespace
}  // namespace horizon::drivers::usb_hid

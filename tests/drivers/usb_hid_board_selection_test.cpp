// Which board the USB HID relay backend takes from the bus: by serial, the only
// one, never another V-USB device sharing 16c0:05df; and the errors when none fits.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>

#include "fakes/fake_usb.hpp"
#include "fakes/fake_usb_log.hpp"
#include "horizon/drivers/hardware_fault.hpp"
#include "horizon/drivers/usb_hid/dcttech_relay_bank.hpp"
#include "horizon/drivers/usb_hid_relay_bank.hpp"

namespace horizon::drivers::usb_hid {
namespace {

using fakes::FakeUsb;
using fakes::FakeUsbDevice;
using ::testing::AllOf;
using ::testing::ElementsAreArray;
using ::testing::HasSubstr;
namespace expect = fakes::expect;

config::UsbHidRelays relays(const std::string& serial = "", int channels = 8) {
  return config::UsbHidRelays{serial, channels};
}

// Opens the bank and returns the fault it throws; fails the test if none.
HardwareFault fault_opening(FakeUsb& usb, const config::UsbHidRelays& config) {
  try {
    open_dcttech_relay_bank(config, usb.bus());
  } catch (const HardwareFault& fault) {
    return fault;
  }
  ADD_FAILURE() << "opening the bank did not fail";
  return HardwareFault(FaultCode::IoError, "none");
}

bool anything_sent(const FakeUsb& usb) {
  return std::any_of(usb.calls().begin(), usb.calls().end(),
                     [](const std::string& call) { return call.starts_with("out "); });
}

void expect_left_alone(const FakeUsbDevice& device) {
  EXPECT_FALSE(device.claimed) << device.name;
  EXPECT_TRUE(device.kernel_driver_attached) << device.name;
  EXPECT_EQ(device.open_handles, 0) << device.name;
}

TEST(UsbHidBoardSelection, TakesTheBoardWithTheConfiguredSerialAndClosesTheOther) {
  FakeUsb usb;
  FakeUsbDevice& other = usb.add_relay_board("ABCDE");
  FakeUsbDevice& wanted = usb.add_relay_board("FGHIJ");
  const auto bank = open_dcttech_relay_bank(relays("FGHIJ"), usb.bus());
  EXPECT_THAT(usb.calls(),
              ElementsAreArray(expect::sequence({{expect::find()},
                                                 expect::probe("1-1"),
                                                 expect::probe("1-2"),
                                                 {expect::release("1-1"), expect::close("1-1")},
                                                 expect::all_off("1-2")})));
  expect_left_alone(other);
  EXPECT_TRUE(wanted.claimed);
  EXPECT_THAT(bank->describe(), HasSubstr("FGHIJ"));
}

TEST(UsbHidBoardSelection, TwoBoardsWithoutASerialIsAnErrorNamingBoth) {
  FakeUsb usb;
  FakeUsbDevice& first = usb.add_relay_board("ABCDE");
  FakeUsbDevice& second = usb.add_relay_board("FGHIJ");
  const HardwareFault fault = fault_opening(usb, relays());
  EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
  EXPECT_THAT(fault.what(),
              AllOf(HasSubstr("2 USB relay boards"), HasSubstr("ABCDE (bus 1 port 1)"),
                    HasSubstr("FGHIJ (bus 1 port 2)"), HasSubstr("set relays.usb-hid.serial")));
  EXPECT_FALSE(anything_sent(usb));
  expect_left_alone(first);
  expect_left_alone(second);
}

TEST(UsbHidBoardSelection, AnEmptyBusIsDeviceNotFound) {
  FakeUsb usb;
  const HardwareFault fault = fault_opening(usb, relays());
  EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
  EXPECT_THAT(fault.what(), AllOf(HasSubstr("no dcttech USB relay board"), HasSubstr("16c0:05df"),
                                  HasSubstr("USBRelay8"), HasSubstr("cable")));
  EXPECT_THAT(usb.calls(), ElementsAreArray({expect::find()}));
}

TEST(UsbHidBoardSelection, AnAbsentSerialIsDeviceNotFoundNamingTheBoardsThatAreThere) {
  FakeUsb usb;
  FakeUsbDevice& present = usb.add_relay_board("ABCDE");
  const HardwareFault fault = fault_opening(usb, relays("QWERT"));
  EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
  EXPECT_THAT(fault.what(), AllOf(HasSubstr("serial QWERT"), HasSubstr("ABCDE (bus 1 port 1)")));
  EXPECT_FALSE(anything_sent(usb));
  expect_left_alone(present);
}

TEST(UsbHidBoardSelection, OtherVusbDevicesAreSkippedWithoutBeingClaimed) {
  FakeUsb usb;
  FakeUsbDevice& digispark = usb.add_other_device("digistump.com", "DigiUSB");
  FakeUsbDevice& wrong_product = usb.add_other_device("www.dcttech.com", "USBasp");
  FakeUsbDevice& wrong_maker = usb.add_other_device("example.org", "USBRelay8");
  FakeUsbDevice& too_many = usb.add_other_device("www.dcttech.com", "USBRelay9");
  usb.add_relay_board("ABCDE");
  const auto bank = open_dcttech_relay_bank(relays(), usb.bus());
  std::vector<std::vector<std::string>> parts{{expect::find()}};
  for (const std::string device : {"1-1", "1-2", "1-3", "1-4"}) {
    parts.push_back(expect::sequence(
        {{expect::open(device)}, expect::strings(device), {expect::close(device)}}));
  }
  parts.push_back(expect::probe("1-5"));
  parts.push_back(expect::all_off("1-5"));
  std::vector<std::string> expected;
  for (const auto& part : parts) {
    expected.insert(expected.end(), part.begin(), part.end());
  }
  EXPECT_THAT(usb.calls(), ElementsAreArray(expected));
  for (const FakeUsbDevice* device : {&digispark, &wrong_product, &wrong_maker, &too_many}) {
    expect_left_alone(*device);
    EXPECT_EQ(device->transfers, 0) << device->name;
  }
}

TEST(UsbHidBoardSelection, OnlyOtherVusbDevicesIsDeviceNotFoundSayingWhatWasSkipped) {
  FakeUsb usb;
  usb.add_other_device("digistump.com", "DigiUSB");
  const HardwareFault fault = fault_opening(usb, relays());
  EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
  EXPECT_THAT(fault.what(), HasSubstr("skipped other V-USB devices with the same id: bus 1 port 1 "
                                      "(\"digistump.com\" \"DigiUSB\")"));
}

TEST(UsbHidBoardSelection, ARelayCountOtherThanTheConfigsIsAClearError) {
  FakeUsb usb;
  FakeUsbDevice& board = usb.add_relay_board("ABCDE", 4);
  const HardwareFault fault = fault_opening(usb, relays("", 8));
  EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
  EXPECT_THAT(fault.what(), AllOf(HasSubstr("ABCDE"), HasSubstr("is a USBRelay4 with 4 relays"),
                                  HasSubstr("relays.usb-hid.channels says 8")));
  EXPECT_FALSE(anything_sent(usb));
  expect_left_alone(board);
}

TEST(UsbHidBoardSelection, ARelayCountMismatchIsCaughtWhenSelectedBySerialToo) {
  FakeUsb usb;
  usb.add_relay_board("ABCDE", 2);
  const HardwareFault fault = fault_opening(usb, relays("ABCDE", 8));
  EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
  EXPECT_THAT(fault.what(), HasSubstr("is a USBRelay2 with 2 relays"));
}

TEST(UsbHidBoardSelection, ABoardClaimedByAnotherProcessIsDeviceBusy) {
  FakeUsb usb;
  FakeUsbDevice& board = usb.add_relay_board("ABCDE");
  board.claimed_by_other_process = true;
  const HardwareFault fault = fault_opening(usb, relays());
  EXPECT_EQ(fault.code(), FaultCode::DeviceBusy);
  EXPECT_THAT(fault.what(), AllOf(HasSubstr("bus 1 port 1 (USBRelay8, LIBUSB_ERROR_BUSY)"),
                                  HasSubstr("held by another program")));
  EXPECT_THAT(usb.calls(),
              ElementsAreArray(expect::sequence(
                  {{expect::find(), expect::open("1-1")},
                   expect::strings("1-1"),
                   {"auto-detach 1-1 on", expect::failing("claim 1-1 #0", "LIBUSB_ERROR_BUSY"),
                    expect::close("1-1")}})));
}

TEST(UsbHidBoardSelection, ABusyBoardMayBeTheConfiguredOneSoItIsDeviceBusy) {
  FakeUsb usb;
  usb.add_relay_board("ABCDE").claimed_by_other_process = true;
  usb.add_relay_board("FGHIJ");
  const HardwareFault fault = fault_opening(usb, relays("ABCDE"));
  EXPECT_EQ(fault.code(), FaultCode::DeviceBusy);
  EXPECT_THAT(fault.what(), AllOf(HasSubstr("bus 1 port 1"), HasSubstr("serial ABCDE")));
}

TEST(UsbHidBoardSelection, ABusyBoardBesideAFreeOneWithoutASerialIsAmbiguous) {
  FakeUsb usb;
  usb.add_relay_board("ABCDE");
  usb.add_relay_board("FGHIJ").claimed_by_other_process = true;
  const HardwareFault fault = fault_opening(usb, relays());
  EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
  EXPECT_THAT(fault.what(), AllOf(HasSubstr("2 USB relay boards"), HasSubstr("ABCDE"),
                                  HasSubstr("in use: bus 1 port 2")));
  EXPECT_FALSE(anything_sent(usb));
}

TEST(UsbHidBoardSelection, WithoutAutoDetachTheKernelDriverMakesTheBoardBusy) {
  FakeUsb usb;
  FakeUsbDevice& board = usb.add_relay_board("ABCDE");
  board.auto_detach_supported = false;  // a platform whose libusb cannot detach
  const HardwareFault fault = fault_opening(usb, relays());
  EXPECT_EQ(fault.code(), FaultCode::DeviceBusy);
  EXPECT_THAT(fault.what(), HasSubstr("held by another program or driver"));
  EXPECT_TRUE(board.kernel_driver_attached);
}

TEST(UsbHidBoardSelection, ADeviceWeMayNotOpenIsNamedWithTheUdevHint) {
  FakeUsb usb;
  usb.add_relay_board("ABCDE").open_status = usb_status::kAccess;
  const HardwareFault fault = fault_opening(usb, relays());
  EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
  EXPECT_THAT(fault.what(), AllOf(HasSubstr("could not open bus 1 port 1 (LIBUSB_ERROR_ACCESS)"),
                                  HasSubstr("udev rule")));
}

TEST(UsbHidBoardSelection, ABoardThatLeavesDuringTheSurveyIsNotTaken) {
  FakeUsb usb;
  FakeUsbDevice& board = usb.add_relay_board("ABCDE");
  board.fails_after_transfers = 0;  // unplugged as its serial is read
  const HardwareFault fault = fault_opening(usb, relays());
  EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound);
  EXPECT_THAT(fault.what(),
              HasSubstr("no state report from bus 1 port 1 (LIBUSB_ERROR_NO_DEVICE)"));
  EXPECT_EQ(board.open_handles, 0);
}

// The real factory on this machine, which has no USB relay board.
TEST(UsbHidBoardSelection, TheRealBackendFindsNoBoardHere) {
  try {
    const auto bank = open_usb_hid_relay_bank(relays());
    GTEST_SKIP() << "a real USB relay board is attached: " << bank->describe();
  } catch (const HardwareFault& fault) {
    if (fault.code() == FaultCode::DeviceBusy) {
      GTEST_SKIP() << "a real USB relay board is attached but busy: " << fault.what();
    }
    EXPECT_EQ(fault.code(), FaultCode::DeviceNotFound) << fault.what();
    EXPECT_THAT(fault.what(), HasSubstr("USB relay board"));
  }
}

}  // namespace
}  // namespace horizon::drivers::usb_hid

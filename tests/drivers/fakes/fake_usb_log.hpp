#pragma once

// The lines FakeUsb writes to its call log, for the tests' expected sequences.
// The setup bytes are spelled out: 21 09 0300 0000 is HID SET_REPORT of feature
// report 0 to interface 0, a1 01 0300 0000 the matching GET_REPORT.

#include <initializer_list>
#include <string>
#include <vector>

namespace horizon::drivers::usb_hid::fakes::expect {

// Concatenates pieces of a sequence: sequence({a}, strings(d), {b}).
inline std::vector<std::string> sequence(std::initializer_list<std::vector<std::string>> parts) {
  std::vector<std::string> all;
  for (const auto& part : parts) {
    all.insert(all.end(), part.begin(), part.end());
  }
  return all;
}

inline std::string find() {
  return "find 16c0:05df";
}
inline std::string open(const std::string& device) {
  return "open " + device;
}
inline std::string close(const std::string& device) {
  return "close " + device;
}
inline std::string release(const std::string& device) {
  return "release " + device + " #0";
}

inline std::vector<std::string> strings(const std::string& device) {
  return {"string " + device + " #1", "string " + device + " #2"};  // manufacturer, product
}

inline std::vector<std::string> claim(const std::string& device) {
  return {"auto-detach " + device + " on", "claim " + device + " #0"};
}

inline std::string set_report(const std::string& device, const std::string& bytes) {
  return "out " + device + " 21 09 0300 0000 [" + bytes + "] 1000ms";
}

inline std::string get_report(const std::string& device) {
  return "in " + device + " a1 01 0300 0000 len 8 1000ms";
}

// Opening a board while surveying the bus: its strings, the claim, and the
// state report that carries its serial.
inline std::vector<std::string> probe(const std::string& device) {
  return sequence({{open(device)}, strings(device), claim(device), {get_report(device)}});
}

inline std::vector<std::string> all_off(const std::string& device) {
  return {set_report(device, "fc 00 00 00 00 00 00 00"), get_report(device)};
}

inline std::string failing(const std::string& call, const std::string& status) {
  return call + " -> " + status;
}

}  // namespace horizon::drivers::usb_hid::fakes::expect

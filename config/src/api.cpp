#include <arpa/inet.h>

#include "object_reader.hpp"
#include "sections.hpp"

namespace horizon::config {
namespace {

bool is_ipv4(const std::string& address) {
  in_addr parsed{};
  return inet_pton(AF_INET, address.c_str(), &parsed) == 1;
}

bool is_ipv6(const std::string& address) {
  in6_addr parsed{};
  return inet_pton(AF_INET6, address.c_str(), &parsed) == 1;
}

// Numeric addresses only (and "localhost"): a host name could resolve to a
// public interface on another day, and a typo like 127.0.0.l must not pass.
Problem check_listen_address(const std::string& address) {
  if (address == "localhost" || is_ipv4(address) || is_ipv6(address))
    return std::nullopt;
  return "expected an IP address such as 127.0.0.1, ::1 or 0.0.0.0, got " + in_quotes(address);
}

bool is_loopback(const std::string& address) {
  return address == "localhost" || address == "::1" ||
         (is_ipv4(address) && address.starts_with("127."));
}

}  // namespace

ApiConfig read_api(const Json& value, const std::string& path, Issues& issues) {
  ApiConfig api;
  ObjectReader in(value, path, issues);
  const bool address_valid =
      in.optional("listen_address", api.listen_address, check_listen_address) ||
      !in.has("listen_address");
  in.optional("port", api.port, between(1, 65535));
  in.optional("token_file", api.token_file);
  if (const Json* names = in.child("host_names"))
    read_array(*names, in.path_of("host_names"), issues, api.host_names, non_empty());
  in.reject_unknown_keys();
  if (address_valid && !is_loopback(api.listen_address) && api.token_file.empty())
    issues.add(in.path_of("token_file"), "required when listen_address is beyond loopback (" +
                                             in_quotes(api.listen_address) +
                                             "): the API must not be open without a token");
  return api;
}

Timing read_timing(const Json& value, const std::string& path, Issues& issues) {
  Timing timing;
  ObjectReader in(value, path, issues);
  in.optional("lamp_settle_ms", timing.lamp_settle_ms, at_least(0));
  in.optional("max_lamp_on_ms", timing.max_lamp_on_ms, above(0));
  in.optional("max_lamps_on", timing.max_lamps_on,
              between(1, static_cast<double>(kLampNames.size())));
  in.reject_unknown_keys();
  return timing;
}

}  // namespace horizon::config

#pragma once

// The cpp-httplib client every request and the event stream share: the same
// timeouts, the bearer token, and httplib's failures in a technician's words.

#include <httplib.h>

#include <memory>
#include <string>

#include "horizon/client/daemon_client.hpp"

namespace horizon::client::detail {

// A client for `endpoint` with the token set; `read_timeout_s` bounds a wait
// for the next bytes (the event stream needs more than its keep-alive period).
std::unique_ptr<httplib::Client> open_http(const Endpoint& endpoint, int read_timeout_s);

// Throws DaemonUnreachable or ClientError for a request that got no reply.
[[noreturn]] void throw_transport_error(const Endpoint& endpoint, httplib::Error error);

// Throws ApiFailure for an error reply: the daemon's {code, message} when the
// body has them, else the HTTP status and the start of the body.
[[noreturn]] void throw_api_failure(int status, const std::string& body);

}  // namespace horizon::client::detail

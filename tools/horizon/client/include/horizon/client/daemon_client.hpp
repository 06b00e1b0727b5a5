#pragma once

// How the `horizon` commands reach horizond: its address (--url, else
// $HORIZON_URL, else http://127.0.0.1:8470), the bearer token for mutating
// routes (--token-file, else $HORIZON_TOKEN_FILE), and JSON requests whose
// failures become one sentence for the technician (docs/api.md).

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>

namespace horizon::client {

inline constexpr const char* kDefaultUrl = "http://127.0.0.1:8470";

// A failure the command reports in one line and exits non-zero for.
class ClientError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Nothing answers at the daemon's address (not started, wrong port).
class DaemonUnreachable : public ClientError {
 public:
  using ClientError::ClientError;
};

// The daemon refused the request: its `{code, message}` (docs/api.md "Errors").
class ApiFailure : public ClientError {
 public:
  ApiFailure(int status, std::string code, const std::string& message)
      : ClientError(message), status_(status), code_(std::move(code)) {}
  int status() const { return status_; }
  const std::string& code() const { return code_; }

 private:
  int status_;
  std::string code_;
};

struct EndpointOptions {
  std::optional<std::string> url;         // --url
  std::optional<std::string> token_file;  // --token-file
};

struct Endpoint {
  std::string url;    // scheme://host:port, no trailing slash
  std::string token;  // empty: no Authorization header
};

// The process environment, or a stand-in (tests).
using Environment = std::function<std::optional<std::string>(const std::string& name)>;
Environment process_environment();

// --url, else $HORIZON_URL, else kDefaultUrl; the token from --token-file,
// else $HORIZON_TOKEN_FILE, read and trimmed. ClientError for a URL that is
// not http(s)://HOST[:PORT] or a token file that cannot be read.
Endpoint resolve_endpoint(const EndpointOptions& options,
                          const Environment& environment = process_environment());

// The one line a technician reads when nothing answers at `url`.
std::string unreachable_message(const std::string& url);

// JSON requests to the daemon, on the caller's thread.
class DaemonClient {
 public:
  explicit DaemonClient(Endpoint endpoint);
  ~DaemonClient();
  DaemonClient(const DaemonClient&) = delete;
  DaemonClient& operator=(const DaemonClient&) = delete;

  // The reply's JSON on a 2xx; ApiFailure on an error reply, DaemonUnreachable
  // when nothing answers, ClientError when the connection breaks.
  nlohmann::json get(const std::string& path);
  nlohmann::json post(const std::string& path,
                      const nlohmann::json& body = nlohmann::json::object());

  const Endpoint& endpoint() const { return endpoint_; }

 private:
  struct Http;
  Endpoint endpoint_;
  std::unique_ptr<Http> http_;
};

}  // namespace horizon::client

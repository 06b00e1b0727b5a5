#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include "horizon/client/daemon_client.hpp"

namespace horizon::client {
namespace {

std::string trimmed(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos)
    return "";
  const auto last = text.find_last_not_of(" \t\r\n");
  return text.substr(first, last - first + 1);
}

std::string checked_url(std::string url, const std::string& source) {
  while (!url.empty() && url.back() == '/')
    url.pop_back();
  // httplib takes scheme://host:port only; a path would be silently dropped.
  static const std::regex form(R"(^https?://(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9._-]+)(:[0-9]{1,5})?$)");
  if (!std::regex_match(url, form)) {
    throw ClientError(source + " '" + url +
                      "' is not a daemon address: give it as http://HOST:PORT, e.g. " +
                      kDefaultUrl);
  }
  return url;
}

std::string read_token(const std::string& file, const std::string& source) {
  std::ifstream in(file);
  if (!in) {
    throw ClientError("cannot read the token file " + file + " (" + source +
                      "): check the path and that this user may read it");
  }
  std::ostringstream text;
  text << in.rdbuf();
  std::string token = trimmed(text.str());
  if (token.empty()) {
    throw ClientError("the token file " + file + " (" + source + ") is empty");
  }
  return token;
}

}  // namespace

Environment process_environment() {
  return [](const std::string& name) -> std::optional<std::string> {
    const char* value = std::getenv(name.c_str());
    if (value == nullptr || *value == '\0')
      return std::nullopt;
    return std::string(value);
  };
}

Endpoint resolve_endpoint(const EndpointOptions& options, const Environment& environment) {
  Endpoint endpoint;
  if (options.url) {
    endpoint.url = checked_url(*options.url, "--url");
  } else if (const auto from_env = environment("HORIZON_URL")) {
    endpoint.url = checked_url(*from_env, "$HORIZON_URL");
  } else {
    endpoint.url = kDefaultUrl;
  }
  if (options.token_file) {
    endpoint.token = read_token(*options.token_file, "--token-file");
  } else if (const auto from_env = environment("HORIZON_TOKEN_FILE")) {
    endpoint.token = read_token(*from_env, "$HORIZON_TOKEN_FILE");
  }
  return endpoint;
}

std::string unreachable_message(const std::string& url) {
  return "horizond is not running at " + url +
         " (nothing answers there): start it with `horizond --config RIG.json` "
         "(or `sudo systemctl start horizond`), or point --url or $HORIZON_URL at the "
         "daemon";
}

}  // namespace horizon::client

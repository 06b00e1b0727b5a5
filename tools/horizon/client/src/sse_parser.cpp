// The text/event-stream framing (WHATWG HTML, "server-sent events"): lines
// "field: value", a blank line ends an event, a line starting ':' is a comment.

#include <charconv>

#include "horizon/client/event_stream.hpp"
#include "horizon/json/bounded_parse.hpp"

namespace horizon::client {

std::vector<ServerEvent> SseParser::feed(std::string_view bytes) {
  std::vector<ServerEvent> complete;
  partial_line_.append(bytes);
  std::size_t start = 0;
  for (std::size_t end; (end = partial_line_.find('\n', start)) != std::string::npos;
       start = end + 1) {
    std::string_view line(partial_line_.data() + start, end - start);
    if (!line.empty() && line.back() == '\r')
      line.remove_suffix(1);
    take_line(line, complete);
  }
  partial_line_.erase(0, start);
  return complete;
}

void SseParser::take_line(std::string_view line, std::vector<ServerEvent>& complete) {
  if (line.empty()) {
    if (has_data_) {
      event_.data = bounded_json::try_parse(data_).value.value_or(nlohmann::json(data_));
      complete.push_back(std::move(event_));
    }
    event_ = ServerEvent{};
    data_.clear();
    has_data_ = false;
    return;
  }
  if (line.front() == ':')
    return;
  const std::size_t colon = line.find(':');
  const std::string_view field = line.substr(0, colon);
  std::string_view value =
      colon == std::string_view::npos ? std::string_view{} : line.substr(colon + 1);
  if (!value.empty() && value.front() == ' ')
    value.remove_prefix(1);
  if (field == "data") {
    if (has_data_)
      data_ += '\n';
    data_.append(value);
    has_data_ = true;
  } else if (field == "event") {
    event_.type = std::string(value);
  } else if (field == "id") {
    std::uint64_t id = 0;
    const auto [end, error] = std::from_chars(value.data(), value.data() + value.size(), id);
    if (error == std::errc{} && end == value.data() + value.size())
      event_.id = id;
  }
}

}  // namespace horizon::client

#include "http_target.hpp"

#include <cstdint>

namespace horizon::daemon::api::wire {

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') {
    return c - '0';
  }
  if (c >= 'a' && c <= 'f') {
    return c - 'a' + 10;
  }
  if (c >= 'A' && c <= 'F') {
    return c - 'A' + 10;
  }
  return -1;
}

// The length of the UTF-8 sequence a lead byte starts and the smallest code
// point of that length (anything below is an overlong form); 0 when `lead`
// cannot start a sequence.
struct SequenceShape {
  int length;
  std::uint32_t smallest;
};
SequenceShape shape_of(unsigned char lead) {
  if (lead < 0x80) {
    return {1, 0};
  }
  if ((lead & 0xE0) == 0xC0) {
    return {2, 0x80};
  }
  if ((lead & 0xF0) == 0xE0) {
    return {3, 0x800};
  }
  if ((lead & 0xF8) == 0xF0) {
    return {4, 0x10000};
  }
  return {0, 0};
}

constexpr std::uint32_t kLeadPayloadMask[] = {0, 0x7F, 0x1F, 0x0F, 0x07};

// The code point at text[at], advancing `at`; nullopt when malformed.
std::optional<std::uint32_t> next_code_point(std::string_view text, std::size_t& at) {
  const auto lead = static_cast<unsigned char>(text[at]);
  const SequenceShape shape = shape_of(lead);
  if (shape.length == 0 || at + static_cast<std::size_t>(shape.length) > text.size()) {
    return std::nullopt;
  }
  std::uint32_t code = lead & kLeadPayloadMask[shape.length];
  for (int i = 1; i < shape.length; ++i) {
    const auto next = static_cast<unsigned char>(text[at + static_cast<std::size_t>(i)]);
    if ((next & 0xC0) != 0x80) {
      return std::nullopt;
    }
    code = (code << 6) | (next & 0x3F);
  }
  const bool surrogate = code >= 0xD800 && code <= 0xDFFF;
  if (code < shape.smallest || surrogate || code > 0x10FFFF) {
    return std::nullopt;
  }
  at += static_cast<std::size_t>(shape.length);
  return code;
}

std::map<std::string, std::string> split_query(std::string_view query, bool& well_formed) {
  std::map<std::string, std::string> out;
  well_formed = true;
  while (!query.empty()) {
    const std::size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view{} : query.substr(amp + 1);
    if (pair.empty()) {
      continue;
    }
    const std::size_t equals = pair.find('=');
    const auto key = percent_decode(pair.substr(0, equals), true);
    const auto value = percent_decode(
        equals == std::string_view::npos ? std::string_view{} : pair.substr(equals + 1), true);
    if (!key || !value || !is_printable_utf8(*key) || !is_printable_utf8(*value)) {
      well_formed = false;
      return {};
    }
    out.emplace(*key, *value);
  }
  return out;
}

}  // namespace

bool is_printable_utf8(std::string_view text) {
  std::size_t at = 0;
  while (at < text.size()) {
    const std::optional<std::uint32_t> code = next_code_point(text, at);
    if (!code || *code < 0x20 || *code == 0x7F) {
      return false;
    }
  }
  return true;
}

std::optional<std::string> percent_decode(std::string_view text, bool plus_is_space) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '%') {
      if (i + 2 >= text.size()) {
        return std::nullopt;
      }
      const int high = hex_value(text[i + 1]);
      const int low = hex_value(text[i + 2]);
      if (high < 0 || low < 0) {
        return std::nullopt;
      }
      out.push_back(static_cast<char>(high * 16 + low));
      i += 2;
    } else {
      out.push_back(plus_is_space && c == '+' ? ' ' : c);
    }
  }
  return out;
}

std::optional<TargetProblem> decode_target(std::string_view target, DecodedTarget& out) {
  if (target.empty() || target.front() != '/') {
    return TargetProblem{"invalid_path", "the request target must be a path starting with '/'"};
  }
  const std::size_t question = target.find('?');
  const std::optional<std::string> path = percent_decode(target.substr(0, question), false);
  if (!path) {
    return TargetProblem{"invalid_path", "the path has a '%' not followed by two hex digits"};
  }
  if (!is_printable_utf8(*path)) {
    return TargetProblem{"invalid_path",
                         "the path, once decoded, is not printable UTF-8 (a byte such as %FF "
                         "or a control character)"};
  }
  bool query_ok = true;
  out.query = question == std::string_view::npos
                  ? std::map<std::string, std::string>{}
                  : split_query(target.substr(question + 1), query_ok);
  if (!query_ok) {
    return TargetProblem{"invalid_argument",
                         "the query string is not printable UTF-8 once decoded, or has a '%' not "
                         "followed by two hex digits"};
  }
  out.path = *path;
  return std::nullopt;
}

}  // namespace horizon::daemon::api::wire

// Parsing with limits: nlohmann's own DOM builder (what json::parse uses)
// builds the value; a SAX handler in front of it counts the nesting and words
// every refusal. nlohmann's public alternative, a parser callback, sees the
// depth but cannot stop the parse there.

#include "horizon/json/bounded_parse.hpp"

#include <functional>
#include <iterator>

namespace horizon::bounded_json {
namespace {

// Hands text to nlohmann's lexer and remembers how far it has read: SAX
// events carry no position, but when a `[` or `{` opens a level too many, the
// lexer has read exactly up to it.
class TextIterator {
 public:
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;

  TextIterator(const char* at, const char** furthest) : at_(at), furthest_(furthest) {}
  reference operator*() const { return *at_; }
  TextIterator& operator++() {
    *furthest_ = ++at_;
    return *this;
  }
  TextIterator operator++(int) {
    TextIterator before = *this;
    ++*this;
    return before;
  }
  bool operator==(const TextIterator& other) const { return at_ == other.at_; }

 private:
  const char* at_;
  const char** furthest_;
};

// The same for a stream, keeping what the lexer read (a line and column need
// it). Reading stops where the parse does: a stream that never ends (a device
// such as /dev/zero named as a file) is refused at its first bad byte rather
// than read into memory.
class StreamIterator {
 public:
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = char;

  StreamIterator() = default;  // the end of any stream
  StreamIterator(std::istream& in, std::string* read) : at_(in), read_(read) {}
  char operator*() const { return *at_; }
  StreamIterator& operator++() {
    read_->push_back(*at_);
    ++at_;
    return *this;
  }
  StreamIterator operator++(int) {
    StreamIterator before = *this;
    ++*this;
    return before;
  }
  bool operator==(const StreamIterator& other) const { return at_ == other.at_; }

 private:
  std::istreambuf_iterator<char> at_;
  std::string* read_ = nullptr;
};

// A token quoted in a message: at most 40 bytes (a 10 MB string must not make
// a 10 MB message) and ASCII only (the message may go into a JSON reply, and
// the token may hold the very bytes that are not UTF-8).
std::string shown(std::string_view token, bool keep_end) {
  constexpr std::size_t kShown = 40;
  constexpr std::size_t kKept = kShown - 3;  // and "..."
  std::string text = token.size() <= kShown ? std::string(token)
                     : keep_end ? "..." + std::string(token.substr(token.size() - kKept))
                                : std::string(token.substr(0, kKept)) + "...";
  for (char& c : text) {
    if (static_cast<unsigned char>(c) >= 0x80)
      c = '?';
  }
  return text;
}

// nlohmann's reason without its "[json.exception.parse_error.101] parse error
// at line 1, column 5: " prefix (the position is given our own way), its
// "last read" token shortened.
std::string syntax_reason(const std::string& last_token, const std::string& what) {
  const std::size_t column = what.find("column ");
  const std::size_t colon = what.find(": ", column == std::string::npos ? 0 : column);
  std::string reason = colon == std::string::npos ? what : what.substr(colon + 2);
  const std::string quoted = "last read: '" + last_token + "'";
  const std::size_t token = reason.find(quoted);
  if (token != std::string::npos)
    reason.replace(token, quoted.size(), "last read: '" + shown(last_token, true) + "'");
  return reason;
}

// nlohmann's exception ids (https://json.nlohmann.me/home/exceptions/).
constexpr int kNumberOverflow = 406;

// The text the lexer has read so far (positions are never beyond it).
using ReadSoFar = std::function<std::string_view()>;

template <class Json>
class BoundedSax final : public nlohmann::json_sax<Json> {
  using Base = nlohmann::json_sax<Json>;

 public:
  BoundedSax(Json& root, ReadSoFar read_so_far, std::size_t max_depth)
      : dom_(root, /*allow_exceptions=*/false),
        read_so_far_(std::move(read_so_far)),
        max_depth_(max_depth) {}

  bool null() override { return dom_.null(); }
  bool boolean(bool value) override { return dom_.boolean(value); }
  bool number_integer(typename Base::number_integer_t value) override {
    return dom_.number_integer(value);
  }
  bool number_unsigned(typename Base::number_unsigned_t value) override {
    return dom_.number_unsigned(value);
  }
  bool number_float(typename Base::number_float_t value,
                    const typename Base::string_t& text) override {
    return dom_.number_float(value, text);
  }
  bool string(typename Base::string_t& value) override { return dom_.string(value); }
  bool binary(typename Base::binary_t& value) override { return dom_.binary(value); }
  bool start_object(std::size_t elements) override {
    return enter() && dom_.start_object(elements);
  }
  bool key(typename Base::string_t& name) override { return dom_.key(name); }
  bool end_object() override {
    --depth_;
    return dom_.end_object();
  }
  bool start_array(std::size_t elements) override { return enter() && dom_.start_array(elements); }
  bool end_array() override {
    --depth_;
    return dom_.end_array();
  }
  bool parse_error(std::size_t position, const std::string& last_token,
                   const nlohmann::detail::exception& error) override {
    if (error.id == kNumberOverflow) {
      // `position` is just past the number; point at its first digit.
      failure_ = failure_at(read_so_far_(), position - std::min(position, last_token.size()),
                            "the number " + shown(last_token, false) +
                                " is too large (numbers must lie between -1.8e308 and 1.8e308)");
    } else {
      // `position` is just past the byte that made no sense.
      failure_ = failure_at(read_so_far_(), position > 0 ? position - 1 : 0,
                            syntax_reason(last_token, error.what()));
    }
    return false;
  }

  const std::optional<Failure>& failure() const { return failure_; }

 private:
  bool enter() {
    if (++depth_ <= max_depth_)
      return true;
    const std::string_view read = read_so_far_();  // up to the `[` or `{` just opened
    failure_ = failure_at(
        read, read.empty() ? 0 : read.size() - 1,
        "arrays and objects nested deeper than " + std::to_string(max_depth_) + " levels");
    return false;
  }

  nlohmann::detail::json_sax_dom_parser<Json> dom_;
  ReadSoFar read_so_far_;
  std::size_t max_depth_;
  std::size_t depth_ = 0;
  std::optional<Failure> failure_;
};

// Parses what `first` to `last` hands out, through nlohmann's lexer.
template <class Json, class Iterator>
Parsed<Json> parse_range(Iterator first, Iterator last, const ReadSoFar& read_so_far,
                         const Limits& limits) {
  Json root;
  BoundedSax<Json> sax(root, read_so_far, limits.max_depth);
  const bool parsed =
      Json::sax_parse(std::move(first), std::move(last), &sax, nlohmann::json::input_format_t::json,
                      /*strict=*/true, limits.allow_comments);
  if (sax.failure())
    return {std::nullopt, *sax.failure()};
  if (!parsed) {  // not expected: every refusal above says why
    const std::string_view read = read_so_far();
    return {std::nullopt, failure_at(read, read.size(), "the text could not be parsed")};
  }
  return {std::move(root), {}};
}

}  // namespace

template <class Json>
Parsed<Json> try_parse(std::string_view text, const Limits& limits) {
  const char* furthest = text.data();
  const ReadSoFar read_so_far = [&] {
    return text.substr(0, static_cast<std::size_t>(furthest - text.data()));
  };
  return parse_range<Json>(TextIterator(text.data(), &furthest),
                           TextIterator(text.data() + text.size(), &furthest), read_so_far, limits);
}

template <class Json>
Parsed<Json> try_parse(std::istream& in, const Limits& limits) {
  std::string read;
  const ReadSoFar read_so_far = [&] { return std::string_view(read); };
  return parse_range<Json>(StreamIterator(in, &read), StreamIterator(), read_so_far, limits);
}

template <class Json>
Json parse(std::string_view text, const Limits& limits) {
  Parsed<Json> parsed = try_parse<Json>(text, limits);
  if (!parsed.value)
    throw ParseError(std::move(parsed.failure));
  return std::move(*parsed.value);
}

template <class Json>
Json parse(std::istream& in, const Limits& limits) {
  Parsed<Json> parsed = try_parse<Json>(in, limits);
  if (!parsed.value)
    throw ParseError(std::move(parsed.failure));
  return std::move(*parsed.value);
}

template Parsed<nlohmann::json> try_parse(std::string_view, const Limits&);
template Parsed<nlohmann::ordered_json> try_parse(std::string_view, const Limits&);
template nlohmann::json parse(std::string_view, const Limits&);
template nlohmann::ordered_json parse(std::string_view, const Limits&);
template Parsed<nlohmann::json> try_parse(std::istream&, const Limits&);
template Parsed<nlohmann::ordered_json> try_parse(std::istream&, const Limits&);
template nlohmann::json parse(std::istream&, const Limits&);
template nlohmann::ordered_json parse(std::istream&, const Limits&);

}  // namespace horizon::bounded_json

// I++ DME wire syntax (spec 1.4.3 §6.1.4.2, §6.2): parsing a CommandLine, pure and stateless.
//
//   Command   :== (Tag | ETag) s Method          Tag "00001".."99999", ETag "E0001".."E9999"
//   Method    :== BasicName SLeftParenS MethodArgList SRightParen
//   Argument  :== String | Number | Property | ETag | BasicName
//   Property  :== Name SLeftParenS [Number {SCommaS Number}] SRightParen
//
// Lines arrive without their CR LF. Spaces are allowed only around commas, around "(" and before
// ")". A line that breaks the syntax throws LineError carrying the spec's error number (8.2):
// 0001 illegal tag (reported with tag E0000), 0002 no space at column 6, 0007 illegal character,
// 0008 protocol error (method syntax), 0509 bad argument (a malformed number or string).
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace omni::ippdme {

/// Maximum line length (spec §6.2), without the CR LF.
constexpr std::size_t kMaxLineLength = 65536;

struct Tag {
  bool event = false;  ///< "E" tag (fast queue); E0000 is the server's own event tag
  int number = 0;      ///< 1..99999 (command) or 0..9999 (event)
  std::string text() const;
  bool operator==(const Tag& o) const { return event == o.event && number == o.number; }
};

/// The server's tag for unsolicited events and for lines whose tag could not be read.
Tag event_tag0();

struct Argument {
  enum class Kind { String, Number, Property, ETag, Name };
  Kind kind = Kind::Name;
  std::string text;            ///< String: its content; Name/Property: the (dotted) name; ETag
  double number = 0;           ///< Number
  std::vector<double> values;  ///< Property: its numbers
  Tag etag;                    ///< ETag

  bool is_property(const std::string& name) const { return kind == Kind::Property && text == name; }
};

struct Command {
  Tag tag;
  std::string name;  ///< case-sensitive method name, e.g. "PtMeas"
  std::vector<Argument> args;
  std::string line;  ///< the whole line as received
};

/// A line that cannot be parsed; `tag` is set when the tag itself was readable.
class LineError : public std::runtime_error {
 public:
  LineError(int number, std::optional<Tag> tag, const std::string& what)
      : std::runtime_error(what), number_(number), tag_(tag) {}
  int number() const { return number_; }
  const std::optional<Tag>& tag() const { return tag_; }

 private:
  int number_;
  std::optional<Tag> tag_;
};

/// Parses one CommandLine (without CR LF). Throws LineError.
Command parse_command(const std::string& line);

/// Parses a Number by the spec's definition (at most 16 digits, exponent of 1-3 digits);
/// std::nullopt if `text` is not one.
std::optional<double> parse_number(const std::string& text);

/// Formats a number for the wire: up to 10 significant digits, no exponent for ordinary
/// magnitudes, never NaN or infinity (those throw std::invalid_argument).
std::string format_number(double value);

/// Quotes a string for the wire; throws std::invalid_argument if it holds '"' or a character
/// outside 32..126.
std::string quote(const std::string& text);

}  // namespace omni::ippdme

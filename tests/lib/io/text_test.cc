// The shared text helpers (derrick/io/text.h) at their edges: empty and all-space text, bytes
// outside ASCII, and the spellings of numbers that files really contain.

#include "derrick/io/text.h"

#include <cmath>
#include <limits>
#include <string>
#include <string_view>

#include <catch2/catch.hpp>

namespace derrick::io {
namespace {

using namespace std::string_view_literals;

TEST_CASE("Trim removes the C locale's white space at both ends and nothing else", "[io][text]") {
  CHECK(Trim("").empty());
  CHECK(Trim(" ").empty());
  CHECK(Trim(" \t\r\n\v\f").empty());
  CHECK(Trim("ft") == "ft");
  CHECK(Trim("  ft \r") == "ft");
  CHECK(Trim("\tWOB (klb)\n") == "WOB (klb)");
  CHECK(Trim(" a  b ") == "a  b");  // inner space stays
  // A no-break space (UTF-8 C2 A0) is not ASCII white space: it stays, as the file wrote it.
  CHECK(Trim("\xC2\xA0x ") == "\xC2\xA0x");
  // A NUL byte is text, not space (the views have a length; nothing stops at it).
  CHECK(Trim(" \0a "sv) == "\0a"sv);

  SECTION("the result is a view into the argument") {
    const std::string_view text = "  m/s  ";
    const std::string_view t = Trim(text);
    CHECK(t.data() == text.data() + 2);
    CHECK(t.size() == 3);
    CHECK(Trim(text.substr(0, 2)).empty());
  }
  for (const char c : kWhiteSpace) CHECK(IsWhiteSpace(c));
  CHECK_FALSE(IsWhiteSpace('\0'));
  CHECK_FALSE(IsWhiteSpace('_'));
  static_assert(Trim(" s ") == "s", "usable in constant expressions");
}

TEST_CASE("Case: ASCII letters only, so a unit's bytes outside ASCII are never changed", "[io][text]") {
  CHECK(ToLower("").empty());
  CHECK(ToUpper("").empty());
  CHECK(ToLower("DateTime 1Z") == "datetime 1z");
  CHECK(ToUpper("dept.ft") == "DEPT.FT");
  CHECK(ToLower("\xC3\x89T\xC3\x89") == "\xC3\x89t\xC3\x89");  // "ÉTÉ": only the T changes
  CHECK(ToUpper('@') == '@');
  CHECK(ToUpper('[') == '[');  // the characters next to 'A'..'Z' and 'a'..'z' stay
  CHECK(ToLower('`') == '`');
  CHECK(ToLower('{') == '{');

  CHECK(EqualsIgnoringCase("", ""));
  CHECK(EqualsIgnoringCase("KPa", "kpa"));
  CHECK(EqualsIgnoringCase("GAL/MIN", "gal/min"));
  CHECK_FALSE(EqualsIgnoringCase("kPa", "kPa "));  // lengths differ
  CHECK_FALSE(EqualsIgnoringCase("", " "));
  CHECK_FALSE(EqualsIgnoringCase("m", "n"));
  CHECK_FALSE(EqualsIgnoringCase("[", "{"));  // 0x5B and 0x7B differ by the case bit but are no letters
}

TEST_CASE("ParseNumber takes the whole text as one number, or nothing", "[io][text]") {
  CHECK(ParseNumber("12.5") == 12.5);
  CHECK(ParseNumber("-3e2") == -300.0);
  CHECK(ParseNumber("+4") == 4.0);    // spreadsheets and LAS writers emit it
  CHECK(ParseNumber("+0.5") == 0.5);
  CHECK(ParseNumber(".5") == 0.5);
  CHECK(ParseNumber("5.") == 5.0);
  CHECK(ParseNumber("-999.25") == -999.25);
  CHECK(ParseNumber("1e-310") == 1e-310);  // subnormal, still representable
  CHECK(std::signbit(*ParseNumber("-0")));

  SECTION("empty, space and partial numbers are not numbers") {
    for (const std::string_view text : {""sv, " "sv, " 1"sv, "1 "sv, "1\r"sv, "1,5"sv, "1.5 m"sv, "1e"sv, "0x10"sv,
                                        "--1"sv, "-"sv, "e5"sv, "one"sv}) {
      INFO(std::string(text));
      CHECK_FALSE(ParseNumber(text).has_value());
    }
  }
  SECTION("a '+' must be followed by an unsigned number") {
    CHECK_FALSE(ParseNumber("+").has_value());
    CHECK_FALSE(ParseNumber("+-1").has_value());
    CHECK_FALSE(ParseNumber("++1").has_value());
    CHECK_FALSE(ParseNumber("-+1").has_value());
  }
  SECTION("out of the double range is not a number; inf and nan are, for the caller to refuse") {
    CHECK_FALSE(ParseNumber("1e999").has_value());
    CHECK_FALSE(ParseNumber("-1e999").has_value());
    CHECK_FALSE(ParseNumber("1e-999").has_value());
    CHECK(ParseNumber("inf") == std::numeric_limits<double>::infinity());
    CHECK(ParseNumber("-inf") == -std::numeric_limits<double>::infinity());
    CHECK(std::isnan(*ParseNumber("nan")));
  }
}

TEST_CASE("Numbers and fields as messages quote them", "[io][text]") {
  CHECK(FormatNumber(0.1) == "0.1");
  CHECK(FormatNumber(1.0 / 3.0) == "0.3333333333");  // ten significant digits
  CHECK(FormatNumber(-2.5e300) == "-2.5e+300");
  CHECK(FormatNumber(std::numeric_limits<double>::quiet_NaN()).find("nan") != std::string::npos);

  CHECK(Shown("") == "''");
  CHECK(Shown("   ") == "'   '");  // the field as it was, spaces visible between the quotes
  const std::string forty(40, 'x');
  CHECK(Shown(forty) == "'" + forty + "'");
  CHECK(Shown(forty + "yz") == "'" + forty + "...'");
  CHECK(Shown(std::string(1 << 20, 'z')).size() == 40 + 5);  // a megabyte field stays short
}

}  // namespace
}  // namespace derrick::io

#include "derrick/text_excerpt.h"

#include <algorithm>

namespace derrick {
namespace {

// The largest cut ≤ `at` that does not split a UTF-8 sequence (continuation bytes are 10xxxxxx).
std::size_t CharacterBoundary(std::string_view text, std::size_t at) {
  at = std::min(at, text.size());
  while (at > 0 && at < text.size() && (static_cast<unsigned char>(text[at]) & 0xC0) == 0x80) --at;
  return at;
}

}  // namespace

std::string Excerpt(std::string_view text, std::size_t max_chars) {
  if (text.size() <= max_chars) return std::string(text);
  std::string out(text.substr(0, CharacterBoundary(text, max_chars)));
  out += "… (" + std::to_string(text.size()) + " characters)";
  return out;
}

std::string ExcerptAround(std::string_view text, std::size_t column, std::size_t radius) {
  const std::size_t at = column > 0 ? column - 1 : 0;
  const std::size_t begin = CharacterBoundary(text, at > radius ? at - radius : 0);
  const std::size_t end = CharacterBoundary(text, at + radius + 1);
  std::string out = begin > 0 ? "…" : "";
  out += text.substr(begin, end - begin);
  if (end < text.size()) out += "…";
  return out;
}

}  // namespace derrick

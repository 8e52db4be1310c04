#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace derrick {

/// `text` as an error message may quote it: whole up to `max_chars` bytes, else its first
/// `max_chars` (cut on a UTF-8 character boundary) followed by "… (N characters)". A message
/// that echoed a 1-MB job value or --set argument whole was itself the problem.
std::string Excerpt(std::string_view text, std::size_t max_chars = 120);

/// The part of `text` around 1-based byte `column`, for a message that points into a long line:
/// at most `radius` bytes either side, each cut end marked "…".
std::string ExcerptAround(std::string_view text, std::size_t column, std::size_t radius = 40);

}  // namespace derrick

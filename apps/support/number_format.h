#pragma once

// The program's number formatting is the library's (derrick/number_format.h): one spelling of
// every number, in the files the library's checks word and in the files the program writes.
#include "derrick/number_format.h"

namespace derrick::app {

using derrick::AppendNumber;
using derrick::FormatNumber;

}  // namespace derrick::app

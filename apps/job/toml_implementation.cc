// The one translation unit that compiles toml++'s implementation (the Debian package is
// header-only; everything else includes it with TOML_HEADER_ONLY=0 to keep builds lean).
#define TOML_IMPLEMENTATION
#include <toml++/toml.h>

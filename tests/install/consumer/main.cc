// Uses derrick through its installed headers and library only. Exits 0 when the values are right.
#include <derrick/input_error.h>
#include <derrick/scalar.h>

#include <cstdio>
#include <string>

namespace {
int failures = 0;
void Check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "derrick_consumer: FAILED %s\n", what);
    ++failures;
  }
}
}  // namespace

int main() {
  // Exact comparisons: Sign returns exactly -1, 0 or +1, ValueOf returns its argument.
  Check(derrick::Sign(-2.5) == -1.0, "Sign(-2.5) == -1");
  Check(derrick::Sign(0.0) == 0.0, "Sign(0) == 0");
  Check(derrick::Sign(3.0) == 1.0, "Sign(3) == +1");
  Check(derrick::ValueOf(4.25) == 4.25, "ValueOf(4.25) == 4.25");
  try {
    throw derrick::InputError("job.toml:3: bad key");
  } catch (const derrick::InputError& e) {
    Check(std::string(e.what()) == "job.toml:3: bad key", "InputError keeps its message");
  }
  if (failures == 0) std::puts("derrick_consumer: ok");
  return failures == 0 ? 0 : 1;
}

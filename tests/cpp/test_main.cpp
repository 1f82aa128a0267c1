// The standalone C++ test executable: runs every registered case, exits non-zero on failure.
#include "check.hpp"

int main() {
  int failed_cases = 0;
  for (const auto& c : check::cases()) {
    const int before = check::failures();
    c.body();
    const bool ok = check::failures() == before;
    failed_cases += ok ? 0 : 1;
    std::printf("%s %s\n", ok ? "ok    " : "FAILED", c.name.c_str());
  }
  const int total = static_cast<int>(check::cases().size());
  std::printf("%d passed, %d failed\n", total - failed_cases, failed_cases);
  return failed_cases == 0 ? 0 : 1;
}

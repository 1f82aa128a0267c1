#pragma once
// A tiny test harness: TEST(name) registers a case; CHECK / CHECK_NEAR record failures.
#include <cmath>
#include <complex>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace check {
struct Case {
  std::string name;
  std::function<void()> body;
};
inline std::vector<Case>& cases() {
  static std::vector<Case> all;
  return all;
}
inline int& failures() {
  static int count = 0;
  return count;
}
struct Register {
  Register(const char* name, std::function<void()> body) { cases().push_back({name, std::move(body)}); }
};
inline void fail(const char* file, int line, const std::string& what) {
  ++failures();
  std::printf("  FAILED %s:%d: %s\n", file, line, what.c_str());
}
template <class A, class B>
double relative_error(const A& a, const B& b) {
  using std::abs;
  const double scale = std::max(abs(b), 1e-300);
  return abs(a - b) / scale;
}
}  // namespace check

#define CHECK_CAT2(a, b) a##b
#define CHECK_CAT(a, b) CHECK_CAT2(a, b)
#define TEST(name)                                                          \
  static void name();                                                       \
  static check::Register CHECK_CAT(register_, name)(#name, name);           \
  static void name()
#define CHECK(condition) \
  do { if (!(condition)) check::fail(__FILE__, __LINE__, #condition); } while (0)
#define CHECK_NEAR(actual, expected, tolerance)                                              \
  do {                                                                                       \
    const double rel_ = check::relative_error((actual), (expected));                         \
    if (!(rel_ <= (tolerance)))                                                              \
      check::fail(__FILE__, __LINE__, std::string(#actual " vs " #expected ": relative error ") + \
                                          std::to_string(rel_) + " > " + std::to_string(tolerance)); \
  } while (0)
#define CHECK_THROWS(statement)                                                   \
  do {                                                                            \
    bool thrown_ = false;                                                         \
    try { statement; } catch (const std::exception&) { thrown_ = true; }          \
    if (!thrown_) check::fail(__FILE__, __LINE__, "expected an exception: " #statement); \
  } while (0)

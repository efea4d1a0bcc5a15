#pragma once
/// \file
/// The three tiers of errors (docs/design.md, code style 8): static_assert for type misuse,
/// EAROL_ASSERT for hot-path preconditions (debug only), EAROL_CHECK at API boundaries (always
/// on, throws).

#include <sstream>
#include <stdexcept>
#include <string>

namespace earol {

/// The one exception type earol libraries throw. The message says what and where.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

namespace detail {
[[noreturn]] inline void throw_check_failure(const char* condition, const char* file, int line,
                                             const std::string& message) {
  std::ostringstream out;
  out << message;
  if (message.empty()) out << "check failed: " << condition;
  (void)file;
  (void)line;
  throw Error(out.str());
}
}  // namespace detail

}  // namespace earol

/// Always-on check at an API boundary; `message` is a stream expression:
///   EAROL_CHECK(mass_kg > 0, "platform.mass_kg must be positive, got " << mass_kg);
#define EAROL_CHECK(condition, message)                                             \
  do {                                                                              \
    if (!(condition)) {                                                             \
      std::ostringstream earol_check_stream_;                                       \
      earol_check_stream_ << message;                                               \
      ::earol::detail::throw_check_failure(#condition, __FILE__, __LINE__,          \
                                           earol_check_stream_.str());              \
    }                                                                               \
  } while (false)

/// Debug-only precondition in hot paths; compiled out when NDEBUG is defined.
#ifdef NDEBUG
#define EAROL_ASSERT(condition) ((void)0)
#else
#define EAROL_ASSERT(condition) \
  ((condition) ? (void)0        \
               : ::earol::detail::throw_check_failure(#condition, __FILE__, __LINE__, ""))
#endif

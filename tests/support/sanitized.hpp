// Test support: whether the tests run under AddressSanitizer. The planner is ten to thirty times
// slower there; the few tests whose subject is a success count or the machine's load, not memory,
// plan fewer cases in such a build (a memory error shows on any case), and say so.
#pragma once

namespace trigrasp::test {

#if defined(__SANITIZE_ADDRESS__)  // GCC
inline constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)  // clang
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif
#else
inline constexpr bool kSanitized = false;
#endif

}  // namespace trigrasp::test

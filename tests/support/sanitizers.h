// Whether this test program was built with AddressSanitizer (the sanitize preset): its
// code runs 5 to 10 times slower, so the tests that run whole sessions shorten them.
#pragma once

namespace physiod::test {

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif

}  // namespace physiod::test

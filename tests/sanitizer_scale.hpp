#pragma once
// Sample counts of the brute-force and statistical tests, smaller in the sanitizer trees.
//
// Under AddressSanitizer / ThreadSanitizer the test code is built without optimisation (the
// src/ layers at -O1, CATHNAV_SANITIZE_LAYER_OPT), where Eigen's expression templates in the
// test bodies are not inlined: with the whole tree at -O0 a brute-force comparison over a
// 1280-face mesh ran about 250 times slower than in the release tree (0.24 s there, 62 s). The
// sanitizer trees are there to find memory errors, undefined behaviour and races, which a fifth
// of the samples exercise just as well; the release tree runs the full counts, which is where
// the statistics are checked.
namespace cathnav::test_scale {

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr bool kSanitizedBuild = true;
#else
inline constexpr bool kSanitizedBuild = false;
#endif

/// `full` in the release tree, a fifth of it (at least 1) in a sanitizer tree.
constexpr int sampleCount(int full) { return kSanitizedBuild ? (full / 5 > 0 ? full / 5 : 1) : full; }

}  // namespace cathnav::test_scale

# Precompiled headers for the third-party headers nearly every translation unit includes.
# Measured on tests/control/test_navigator.cpp (gcc 12, -O2 -g1): 9 s to compile, of which
# 3.3 s is parsing gtest, gmock and Eigen alone; with 191 translation units in three build
# trees, that parsing was a quarter of CI's time. Each target compiles its own header once.
# The fuzz tree (clang) builds without them, so a file that forgets an include still fails there
# and in any build configured with -DCATHNAV_PCH=OFF.
option(CATHNAV_PCH "Precompile the heavy third-party headers of each target" ON)

set(CATHNAV_PCH_CORE <algorithm> <array> <cmath> <cstdint> <functional> <map> <memory> <optional>
    <string> <vector> <Eigen/Dense>)
set(CATHNAV_PCH_TEST ${CATHNAV_PCH_CORE} <gtest/gtest.h> <gmock/gmock.h>)

# cathnav_pch(TARGET HEADERS...): the given header list, when CATHNAV_PCH is on.
function(cathnav_pch target)
  if(CATHNAV_PCH)
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()

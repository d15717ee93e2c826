# Warnings are errors everywhere in CathNav's own code.
add_library(cathnav_warnings INTERFACE)
target_compile_options(cathnav_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror)

set(CATHNAV_SANITIZE_LAYER_OPT "-O1" CACHE STRING "Optimisation of the src/ layers in a sanitizer tree (empty: the build type's)")

# cathnav_layer(NAME DIR DEPS...) builds one architecture layer from every .cpp in src/DIR.
# Layers are globbed so that adding a file never needs a CMake edit.
function(cathnav_layer name dir)
  file(GLOB _srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${dir}/*.cpp)
  if(_srcs)
    add_library(${name} STATIC ${_srcs})
    target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/include)
    target_link_libraries(${name} PUBLIC ${ARGN} PRIVATE cathnav_warnings)
    set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    if(CATHNAV_SANITIZE AND CATHNAV_SANITIZE_LAYER_OPT)
      # The sanitizer trees are Debug builds (-O0). Eigen-heavy layer code at -O0 under a
      # sanitizer runs ~300x slower than the release tree, which made the benchmark-driven tests
      # the long pole of CI; the layers get light optimisation, the tests stay at -O0.
      target_compile_options(${name} PRIVATE ${CATHNAV_SANITIZE_LAYER_OPT})
    endif()
    cathnav_pch(${name} ${CATHNAV_PCH_CORE})
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${PROJECT_SOURCE_DIR}/include)
    target_link_libraries(${name} INTERFACE ${ARGN})
  endif()
endfunction()

# How ctest runs a GoogleTest executable. 0: one ctest entry per test case (the release tree:
# a failure names its test, and -j balances well). N > 0: the executable runs as N shards
# (GoogleTest's GTEST_TOTAL_SHARDS / GTEST_SHARD_INDEX split its tests between them), each shard
# one process: the sanitizer trees pay 0.1-0.6 s of start-up per process (Qt's more), which
# over ~900 test cases was a quarter of the ASan stage. A shard's log names the failing test.
set(CATHNAV_TEST_SHARDS 0 CACHE STRING "0: a ctest entry per test case; N > 0: N shards per test executable")

# cathnav_register_tests(TARGET [ENV VAR=VALUE...]) adds TARGET's tests to ctest as above.
function(cathnav_register_tests target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "ENV")
  if(CATHNAV_TEST_SHARDS GREATER 0)
    math(EXPR _last "${CATHNAV_TEST_SHARDS} - 1")
    foreach(_i RANGE ${_last})
      add_test(NAME ${target}/shard${_i} COMMAND ${target} --gtest_brief=1)
      set_tests_properties(${target}/shard${_i} PROPERTIES TIMEOUT 1800
        ENVIRONMENT "GTEST_TOTAL_SHARDS=${CATHNAV_TEST_SHARDS};GTEST_SHARD_INDEX=${_i};${arg_ENV}")
    endforeach()
  elseif(arg_ENV)
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 ENVIRONMENT "${arg_ENV}")
  else()
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  endif()
endfunction()

# cathnav_test_dir(DIR LIBS...) makes one GoogleTest executable per tests/DIR.
function(cathnav_test_dir dir)
  file(GLOB _srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/${dir}/*.cpp)
  if(NOT _srcs)
    return()
  endif()
  string(REPLACE "/" "_" _name ${dir})
  add_executable(test_${_name} ${_srcs})
  target_include_directories(test_${_name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(test_${_name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main GTest::gmock cathnav_warnings)
  target_compile_definitions(test_${_name} PRIVATE CATHNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  cathnav_pch(test_${_name} ${CATHNAV_PCH_TEST})
  cathnav_unity_test_options(test_${_name})
  cathnav_register_tests(test_${_name})
endfunction()

# In a unity build each .cpp is #included into a generated file, and GCC then warns that a
# GoogleTest TEST_F class (global namespace) derives from a fixture in the test file's anonymous
# namespace, as it would for a header. In a unity translation unit that is by construction, not
# a leak of an internal type, so the warning is off for test targets there.
function(cathnav_unity_test_options target)
  if(CMAKE_UNITY_BUILD)
    target_compile_options(${target} PRIVATE -Wno-subobject-linkage)
  endif()
endfunction()

# A tiny engine that consumes niff2 (docs/packaging.md), built by .ci/run in three ways:
#   cmake -S tests/consumer -B <dir> -DCMAKE_PREFIX_PATH=<install prefix>        # find_package
#   cmake -S tests/consumer -B <dir> -DNIFF2_CONSUMER_MODE=fetchcontent -DNIFF2_CHECKOUT=<checkout>
#   cmake -S tests/consumer -B <dir> -DNIFF2_CONSUMER_MODE=subdirectory -DNIFF2_CHECKOUT=<checkout>
cmake_minimum_required(VERSION 3.21)
project(niff2_consumer LANGUAGES CXX)

set(NIFF2_CONSUMER_MODE "package" CACHE STRING "How to get niff2: package, fetchcontent, subdirectory")
set(NIFF2_CHECKOUT "" CACHE PATH "niff2 checkout (fetchcontent and subdirectory modes)")

if(NIFF2_CONSUMER_MODE STREQUAL "package")
  find_package(niff2 0.1 CONFIG REQUIRED)
  message(STATUS "niff2 ${niff2_VERSION} from ${niff2_DIR} (shared: ${niff2_SHARED})")
elseif(NIFF2_CONSUMER_MODE STREQUAL "fetchcontent")
  include(FetchContent)
  FetchContent_Declare(niff2 SOURCE_DIR ${NIFF2_CHECKOUT})
  FetchContent_MakeAvailable(niff2)
elseif(NIFF2_CONSUMER_MODE STREQUAL "subdirectory")
  add_subdirectory(${NIFF2_CHECKOUT} niff2)
else()
  message(FATAL_ERROR "NIFF2_CONSUMER_MODE must be package, fetchcontent or subdirectory")
endif()

# Embedded niff2 builds only its library: no tests, benchmarks, tools or helper libraries.
foreach(t niff2_tests niff2_bench niff2 niff2_testlib niff2_content niff2_plot niff2_import)
  if(TARGET ${t})
    message(FATAL_ERROR "niff2 leaked target ${t} into a project that embeds it")
  endif()
endforeach()

add_executable(consumer main.cpp)
target_compile_options(consumer PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(consumer PRIVATE niff2::engine)

cmake_minimum_required(VERSION 3.20)
project(latentmap VERSION 0.1.0 LANGUAGES CXX)

# Anything that trains is built with release-grade flags; Debug is for gdb only.
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_CXX_FLAGS_RELEASE "-O3")

# ccache, when present, shares object files between checkouts and rebuilds.
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(LATENTMAP_NATIVE "Use the build machine's vector instructions (-march=native)" ON)
option(LATENTMAP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(dnnl REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Freetype REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Catch2 2 REQUIRED)
find_package(EXPAT REQUIRED)  # tests only: SVG figures must parse as XML
find_package(OpenMP REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

add_library(latentmap_flags INTERFACE)
target_compile_options(latentmap_flags INTERFACE -Wall -Wextra -Wno-unused-parameter $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
# Nothing reads errno after a math call; without it GCC vectorises loops over std::sqrt (the
# optimiser step over 14.8 M parameters ran scalar square roots: 20 ms of a 60 ms training step).
target_compile_options(latentmap_flags INTERFACE -fno-math-errno)
if(LATENTMAP_NATIVE)
  target_compile_options(latentmap_flags INTERFACE -march=native)
endif()
if(LATENTMAP_SANITIZE)
  target_compile_options(latentmap_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  # GCC 12 reports its own AVX-512 intrinsics (inlined from Eigen) as reading an uninitialised
  # value in this build, 124 times; the normal build keeps the warning and shows none.
  target_compile_options(latentmap_flags INTERFACE $<$<CXX_COMPILER_ID:GNU>:-Wno-uninitialized>)
  target_link_options(latentmap_flags INTERFACE -fsanitize=address,undefined)
endif()
target_compile_definitions(latentmap_flags INTERFACE
  LATENTMAP_VERSION="${PROJECT_VERSION}"
  LATENTMAP_ASSET_DIR="${CMAKE_SOURCE_DIR}/assets")

# core: no GL, no PNG.
file(GLOB_RECURSE CORE_SOURCES CONFIGURE_DEPENDS core/*.cpp)
add_library(core STATIC ${CORE_SOURCES})
target_include_directories(core PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(core PUBLIC latentmap_flags Eigen3::Eigen nlohmann_json::nlohmann_json
  OpenMP::OpenMP_CXX Threads::Threads
  PRIVATE DNNL::dnnl ${OpenCV_LIBS} ZLIB::ZLIB OpenSSL::Crypto)
target_include_directories(core PRIVATE ${OpenCV_INCLUDE_DIRS} ${CMAKE_BINARY_DIR}/generated)
# The source revision is refreshed on every build but rewritten only when it changes.
add_custom_target(latentmap_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/revision.inc
          -P ${CMAKE_SOURCE_DIR}/cmake/revision.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/revision.inc)
add_dependencies(core latentmap_revision)

# render: offscreen GL, fonts, PNG.
file(GLOB_RECURSE RENDER_SOURCES CONFIGURE_DEPENDS render/*.cpp)
add_library(render STATIC ${RENDER_SOURCES})
target_link_libraries(render PUBLIC core PRIVATE PkgConfig::OSMESA PNG::PNG Freetype::Freetype ${OpenCV_LIBS})
target_include_directories(render PRIVATE ${OpenCV_INCLUDE_DIRS})

# report: run folders, HTML, the CLI's commands.
file(GLOB_RECURSE REPORT_SOURCES CONFIGURE_DEPENDS report/*.cpp)
list(FILTER REPORT_SOURCES EXCLUDE REGEX ".*/report/main\\.cpp$")
add_library(report STATIC ${REPORT_SOURCES})
target_link_libraries(report PUBLIC render core CLI11::CLI11 PRIVATE OpenSSL::Crypto ${OpenCV_LIBS}
  DNNL::dnnl PNG::PNG Freetype::Freetype ZLIB::ZLIB)
target_include_directories(report PRIVATE ${OpenCV_INCLUDE_DIRS} ${CMAKE_BINARY_DIR}/generated)
# bench plan draws its latent points with std::normal_distribution, inlined into the file. With
# FMA contraction the compiler may fuse its multiply-adds or not depending on the code around
# them, which moves a point by an ulp; gd-length's accept/reject tests then take other steps
# and the decoded-row counts change with any edit of the file. Without contraction every
# operation rounds as written, so the points, and the counts, depend on the seed alone.
set_source_files_properties(report/cli/bench_plan.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
# The report stylesheet is compiled in, so a report never depends on where the binary runs.
file(READ ${CMAKE_SOURCE_DIR}/assets/css/report.css LATENTMAP_REPORT_CSS)
configure_file(report/report_css.h.in ${CMAKE_BINARY_DIR}/generated/report/report_css.h @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/assets/css/report.css)

add_executable(latentmap report/main.cpp)
target_link_libraries(latentmap PRIVATE report)

# One Catch2 binary for every unit; ctest runs it.
enable_testing()
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS tests/*.cpp)
add_executable(latentmap_tests ${TEST_SOURCES})
target_link_libraries(latentmap_tests PRIVATE report Catch2::Catch2 DNNL::dnnl ${OpenCV_LIBS} PNG::PNG EXPAT::EXPAT)
target_include_directories(latentmap_tests PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(latentmap_tests PRIVATE
  LATENTMAP_BINARY="$<TARGET_FILE:latentmap>"
  LATENTMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(latentmap_tests latentmap)
include(Catch)
catch_discover_tests(latentmap_tests PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=2")

# libFuzzer targets for every reader of outside data (clang only): scripts/fuzz.sh.
option(LATENTMAP_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang)" OFF)
if(LATENTMAP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LATENTMAP_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  target_compile_options(latentmap_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  target_link_options(latentmap_flags INTERFACE -fsanitize=address,undefined)
  add_custom_target(fuzz_all)
  file(GLOB FUZZ_SOURCES CONFIGURE_DEPENDS tests/fuzz/fuzz_*.cpp)
  foreach(source ${FUZZ_SOURCES})
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} EXCLUDE_FROM_ALL ${source})
    target_link_libraries(${name} PRIVATE report)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzz_all ${name})
  endforeach()
endif()

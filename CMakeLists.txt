cmake_minimum_required(VERSION 3.25)
project(conifer VERSION 0.1.0 LANGUAGES C CXX)

# Real-time rendering of conifer forests with analytic hierarchical LOD shaders.
# Each folder of src/ is a static library; target_link_libraries enforces the
# direction scene -> terrain/lsystem -> forest -> gl -> render -> platform -> app.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
find_package(PkgConfig REQUIRED)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(CONIFER_WITH_OSMESA "Build the OSMesa headless backend (gone from Mesa 25.1)" ON)
option(CONIFER_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CONIFER_BUILD_TESTS "Build the test suite" ON)
option(CONIFER_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)
# libFuzzer targets of the parsers (tests/fuzz/, `make fuzz`): clang only, in a build of
# its own; every library is instrumented for coverage, ASan and UBSan.
option(CONIFER_FUZZ "Build the libFuzzer targets of tests/fuzz (clang)" OFF)

add_library(conifer_warnings INTERFACE)
target_compile_options(conifer_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(CONIFER_SANITIZE)
    add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    add_link_options(-fsanitize=address,undefined)
    add_compile_definitions(CONIFER_SANITIZE_BUILD=1)
endif()
if(CONIFER_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
        message(FATAL_ERROR "CONIFER_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
    endif()
    add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                        -fno-sanitize-recover=undefined)
    add_link_options(-fsanitize=address,undefined)
endif()

find_package(glm REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
# Debian's OpenImageIOConfig.cmake names /usr/include/opencv4, which libopenimageio-dev
# does not pull in; its pkg-config file is self-contained.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET GLOBAL OpenImageIO)
add_library(OpenImageIO::OpenImageIO ALIAS PkgConfig::OIIO)
find_package(glfw3 3.3 REQUIRED)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
if(CONIFER_WITH_OSMESA)
    pkg_check_modules(OSMESA IMPORTED_TARGET osmesa)
    if(NOT OSMESA_FOUND)
        message(STATUS "OSMesa not found: building without the osmesa backend")
        set(CONIFER_WITH_OSMESA OFF)
    endif()
endif()
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)

include(cmake/Glad.cmake)

# Shaders are looked up at run time: $CONIFER_GLSL_DIR, then <prefix>/share/conifer/glsl
# next to the installed binary, then the source tree.
set(CONIFER_GLSL_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/glsl")
set(CONIFER_ASSETS_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/assets")

add_subdirectory(src)

if(CONIFER_BUILD_TESTS)
    enable_testing()
    find_package(GTest REQUIRED)
    add_subdirectory(tests)
endif()
if(CONIFER_FUZZ AND NOT TARGET conifer_fuzz_targets)
    add_subdirectory(tests/fuzz) # tests off, or CONIFER_ONLY_TESTS left it out
endif()

install(TARGETS conifer RUNTIME DESTINATION bin)
install(DIRECTORY glsl/ DESTINATION share/conifer/glsl)
install(DIRECTORY assets/ DESTINATION share/conifer/assets)

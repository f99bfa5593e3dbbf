cmake_minimum_required(VERSION 3.25)
project(ember LANGUAGES CXX VERSION 0.1.0)

option(EMBER_WERROR "Treat compiler warnings as errors" OFF)
option(EMBER_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(Vulkan REQUIRED COMPONENTS glslangValidator)
find_package(OpenVDB REQUIRED)
find_package(OpenImageIO REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 QUIET)
find_package(fmt REQUIRED)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)  # content hashes of a render's identity

# Debian's OpenImageIO target lists /usr/include/opencv4, which only exists with
# OpenCV installed; CMake refuses to generate with a missing include directory.
get_target_property(_oiio_inc OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
if(_oiio_inc)
  list(FILTER _oiio_inc EXCLUDE REGEX "opencv4")
  set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_inc}")
endif()

add_compile_options(-Wall -Wextra)
if(EMBER_WERROR)
  add_compile_options(-Werror)
endif()
if(EMBER_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(shaders)
add_subdirectory(src)

enable_testing()
add_subdirectory(tests)

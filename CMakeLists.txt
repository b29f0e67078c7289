cmake_minimum_required(VERSION 3.25)
project(Penumbra VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# Every dependency is a Debian 12 package (tools/install-deps.sh).
find_package(CGAL REQUIRED)
find_package(embree 3.13 REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenImageIO REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json REQUIRED)  # JSON output (also tinygltf's parser)
find_package(GTest REQUIRED)
# Command lines (header-only).
find_package(CLI11 REQUIRED)
# The viewer: GLFW for the window and context, epoxy as the OpenGL loader.
find_package(glfw3 REQUIRED)
find_package(OpenGL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)

enable_testing()

# Dependencies point one way: aspect <- radiosity <- renderer <- viewer/tools.
add_subdirectory(aspect)
add_subdirectory(radiosity)
add_subdirectory(renderer)
add_subdirectory(viewer)
add_subdirectory(tools)
add_subdirectory(tests)

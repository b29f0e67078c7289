// The one place the viewer includes OpenGL and GLFW: epoxy is the loader (it resolves
// every entry point against the current context), so GLFW must not include a GL header.
#pragma once
#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

// GLFW, opened when a window is first asked for rather than linked: linked, it and the X11
// libraries under it (seven in all) were loaded by every run of cubist, a window or not, at
// about 1.2 ms a start, and the command starts twice (see app/cubist.cpp's main).
#pragma once

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>  // after volk.h (through the includer), so that it declares glfwCreateWindowSurface

namespace cubist::vk {

// The GLFW functions the preview calls, named as GLFW names them without the prefix.
struct GlfwLibrary {
  decltype(&::glfwSetErrorCallback) SetErrorCallback;
  decltype(&::glfwInit) Init;
  decltype(&::glfwTerminate) Terminate;
  decltype(&::glfwVulkanSupported) VulkanSupported;
  decltype(&::glfwGetRequiredInstanceExtensions) GetRequiredInstanceExtensions;
  decltype(&::glfwWindowHint) WindowHint;
  decltype(&::glfwCreateWindow) CreateWindow;
  decltype(&::glfwDestroyWindow) DestroyWindow;
  decltype(&::glfwCreateWindowSurface) CreateWindowSurface;
  decltype(&::glfwGetWindowSize) GetWindowSize;
  decltype(&::glfwGetFramebufferSize) GetFramebufferSize;
  decltype(&::glfwGetCursorPos) GetCursorPos;
  decltype(&::glfwGetKey) GetKey;
  decltype(&::glfwSetWindowUserPointer) SetWindowUserPointer;
  decltype(&::glfwGetWindowUserPointer) GetWindowUserPointer;
  decltype(&::glfwSetKeyCallback) SetKeyCallback;
  decltype(&::glfwSetMouseButtonCallback) SetMouseButtonCallback;
  decltype(&::glfwSetCursorPosCallback) SetCursorPosCallback;
  decltype(&::glfwSetScrollCallback) SetScrollCallback;
  decltype(&::glfwWindowShouldClose) WindowShouldClose;
  decltype(&::glfwSetWindowShouldClose) SetWindowShouldClose;
  decltype(&::glfwSetWindowTitle) SetWindowTitle;
  decltype(&::glfwPollEvents) PollEvents;
};

// Opens the library (once; it stays open) from the system's library paths, never the working
// folder. Throws VulkanUnavailable, naming what is missing, when it or one of its functions
// cannot be found.
const GlfwLibrary& glfw_library();

}  // namespace cubist::vk

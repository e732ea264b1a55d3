#include "vulkan_window.h"  // volk.h before GLFW's header
#include "glfw_library.h"

#include <dlfcn.h>

#include <mutex>
#include <optional>
#include <string>

#include "vulkan_error.h"

namespace cubist::vk {

namespace {

// The library's name as its runtime package installs it (Debian: libglfw3): the major version,
// so that a build's headers and the library it opens agree.
constexpr const char* library_name = "libglfw.so.3";

template <class Function>
void bind(void* library, Function& function, const char* name) {
  void* symbol = dlsym(library, name);
  if (!symbol)
    throw VulkanUnavailable(std::string("cannot open a window: ") + library_name + " has no " + name);
  function = reinterpret_cast<Function>(symbol);
}

GlfwLibrary open_library() {
  void* library = dlopen(library_name, RTLD_NOW | RTLD_LOCAL);
  if (!library) {
    const char* why = dlerror();
    throw VulkanUnavailable(std::string("cannot open a window: ") + (why ? why : library_name) +
                            " (Debian: apt-get install libglfw3)");
  }
  GlfwLibrary glfw{};
  try {
#define CUBIST_BIND(name) bind(library, glfw.name, "glfw" #name)
    CUBIST_BIND(SetErrorCallback);
    CUBIST_BIND(Init);
    CUBIST_BIND(Terminate);
    CUBIST_BIND(VulkanSupported);
    CUBIST_BIND(GetRequiredInstanceExtensions);
    CUBIST_BIND(WindowHint);
    CUBIST_BIND(CreateWindow);
    CUBIST_BIND(DestroyWindow);
    CUBIST_BIND(CreateWindowSurface);
    CUBIST_BIND(GetWindowSize);
    CUBIST_BIND(GetFramebufferSize);
    CUBIST_BIND(GetCursorPos);
    CUBIST_BIND(GetKey);
    CUBIST_BIND(SetWindowUserPointer);
    CUBIST_BIND(GetWindowUserPointer);
    CUBIST_BIND(SetKeyCallback);
    CUBIST_BIND(SetMouseButtonCallback);
    CUBIST_BIND(SetCursorPosCallback);
    CUBIST_BIND(SetScrollCallback);
    CUBIST_BIND(WindowShouldClose);
    CUBIST_BIND(SetWindowShouldClose);
    CUBIST_BIND(SetWindowTitle);
    CUBIST_BIND(PollEvents);
#undef CUBIST_BIND
  } catch (...) {
    dlclose(library);
    throw;
  }
  return glfw;
}

}  // namespace

const GlfwLibrary& glfw_library() {
  // A failed open is tried again by the next window: a later call may find what was missing.
  static std::mutex mutex;
  static std::optional<GlfwLibrary> opened;
  const std::lock_guard<std::mutex> lock(mutex);
  if (!opened) opened = open_library();
  return *opened;
}

}  // namespace cubist::vk

/* Opens the module named by argv[1], uses it and closes it, as the Vulkan loader does with a
 * driver. Built twice (tests/CMakeLists.txt): with cubist_keep_modules_loaded, LeakSanitizer must
 * find nothing at exit; without it, it must report the module's 128 bytes (so the first test can
 * fail). */
#include <dlfcn.h>
#include <stdio.h>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  void* module = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
  if (!module) {
    fprintf(stderr, "unload_module: %s\n", dlerror());
    return 2;
  }
  int (*entry)(void) = (int (*)(void))dlsym(module, "module_entry");
  if (!entry || entry() != 1) return 2;
  dlclose(module);
  puts("unload_module: module used and closed");
  return 0;
}

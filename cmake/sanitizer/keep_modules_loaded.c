/* Linked into the sanitizer build's programs that load Vulkan (cmake/vulkan.cmake), never into a
 * user's build. LeakSanitizer looks for leaks at exit, after the Vulkan loader has unloaded the
 * drivers it opened: what a driver keeps for the life of the process (Mesa's CPU detection result,
 * its per-thread buffers) is then pointed at only from the unloaded module's memory, so it is
 * reported as leaked, with `<unknown module>` for every frame of it and nothing a suppression
 * could match. Which allocations those are depends on the processor (AMD's and Intel's cache
 * detection differ). A dlclose that keeps every module loaded leaves the drivers' globals where
 * LeakSanitizer scans for pointers, so their memory is reachable as it really is, while a leak of
 * cubist's own memory is still reported: no suppression, no leak check turned off. The program's
 * own definition wins over libc's because the link exports it (-Wl,--export-dynamic-symbol). */
int dlclose(void* handle);

int dlclose(void* handle) {
  (void)handle;
  return 0;
}

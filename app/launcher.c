/* The `cubist` command users run: it sets what the solver needs set before its libraries load,
 * then starts the solver program (cubist-engine) in its place.
 *
 * Two settings are read before any program's main: OMP_WAIT_POLICY by libgomp as it loads, and
 * GLIBC_TUNABLES by the dynamic loader (app/cubist.cpp says what each is for). cubist-engine
 * started on its own sets them and starts itself again, which loads its dozen libraries twice:
 * 3.4 ms of a 30 ms run on a 2.5k-vertex mesh. This program needs only libc, so starting it and
 * then the engine costs well under the engine's second start.
 *
 * The engine is found beside this program's own file (/proc/self/exe, never argv[0], PATH or the
 * working directory, which may be a downloaded model's folder): where the install puts it, then
 * where the build tree has it. */
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/auxv.h>
#include <unistd.h>

#include "start_environment.h"

#ifndef CUBIST_ENGINE_INSTALLED
#error "CUBIST_ENGINE_INSTALLED: the engine's path relative to the installed command's folder"
#endif
#ifndef CUBIST_ENGINE_BUILT
#error "CUBIST_ENGINE_BUILT: the engine's path relative to the build tree's command"
#endif

/* `folder`/`relative` into `path`; 0 where it does not fit. */
static int join(char* path, size_t size, const char* folder, const char* relative) {
  const int written = snprintf(path, size, "%s/%s", folder, relative);
  return written > 0 && (size_t)written < size;
}

/* This program's own file, resolved, into `self` (PATH_MAX bytes): /proc/self/exe, or where
 * /proc is not mounted (a bare container) the path execve was given, which the kernel keeps
 * (AT_EXECFN), resolved against the working directory the program started in. */
static int own_file(char* self) {
  const ssize_t length = readlink("/proc/self/exe", self, PATH_MAX - 1);
  if (length > 0) {
    self[length] = '\0';
    return 1;
  }
  const char* executed = (const char*)getauxval(AT_EXECFN);
  return executed && realpath(executed, self) != NULL;
}

int main(int argc, char** argv) {
  set_start_environment();
  /* Started with no arguments at all (not even its name, as execve allows): the engine gets one. */
  char name[] = "cubist";
  char* no_arguments[] = {name, NULL};
  if (argc < 1) argv = no_arguments;

  char self[PATH_MAX];
  if (!own_file(self)) {
    fprintf(stderr, "cubist: error: cannot find where this program lies (/proc/self/exe: %s)\n", strerror(errno));
    return 127;
  }
  char* slash = strrchr(self, '/');
  if (slash) *slash = '\0';

  const char* candidates[] = {CUBIST_ENGINE_INSTALLED, CUBIST_ENGINE_BUILT};
  char path[PATH_MAX + 64];
  for (size_t k = 0; k < sizeof candidates / sizeof candidates[0]; ++k) {
    if (!join(path, sizeof path, self, candidates[k])) continue;
    execv(path, argv); /* returns only where it could not start */
    if (errno != ENOENT) {
      fprintf(stderr, "cubist: error: cannot start the solver %s: %s\n", path, strerror(errno));
      return 126;
    }
  }
  join(path, sizeof path, self, CUBIST_ENGINE_INSTALLED);
  fprintf(stderr, "cubist: error: the solver %s is missing (reinstall cubist)\n", path);
  return 127;
}

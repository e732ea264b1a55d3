/* A stand-in for a Vulkan driver: on first use it allocates data it keeps for the life of the
 * process, in a pthread_once, as Mesa's CPU detection does, and never frees it. */
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

static char* process_data;
static pthread_once_t once = PTHREAD_ONCE_INIT;

static void detect(void) {
  process_data = realloc(NULL, 128);
  if (process_data) memset(process_data, 1, 128);
}

int module_entry(void);
int module_entry(void) {
  pthread_once(&once, detect);
  return process_data ? process_data[0] : 0;
}

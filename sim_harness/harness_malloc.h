/* harness_malloc.h: the allocation counter's entry points (harness_malloc.c, built as
 * harness_malloc.so and preloaded with LD_PRELOAD, not linked in): weak, so NULL when it is not
 * preloaded. Read by main (whether to re-exec under it), the run loop and the viewer. */
#ifndef HARNESS_MALLOC_H
#define HARNESS_MALLOC_H

long harness_malloc_calls(void) __attribute__((weak));        /* the whole process's malloc-family calls */
long harness_malloc_thread_calls(void) __attribute__((weak)); /* the calling thread's */

#endif /* HARNESS_MALLOC_H */

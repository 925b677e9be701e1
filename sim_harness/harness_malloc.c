/* harness_malloc.c: harness_malloc.so, a counting allocator interposer for the harness.
 *
 * Loaded with LD_PRELOAD (the harness re-executes itself with it when the .so sits beside
 * the binary), it counts every malloc-family call, in the program and in the shared
 * libraries it uses (MuJoCo included), and forwards it to glibc's __libc_* functions. The
 * harness reads the counts through weak symbols: harness_malloc_calls() for the whole
 * process, harness_malloc_thread_calls() for the calling thread (the viewer counts its
 * simulation ticks apart from the GL driver's threads).
 */
#include <stddef.h>

extern void* __libc_malloc(size_t n);
extern void* __libc_calloc(size_t n, size_t size);
extern void* __libc_realloc(void* p, size_t n);
extern void* __libc_memalign(size_t align, size_t n);
extern void __libc_free(void* p);

long harness_malloc_calls(void);
long harness_malloc_thread_calls(void);
void* malloc(size_t n);
void* calloc(size_t n, size_t size);
void* realloc(void* p, size_t n);
void free(void* p);
void* memalign(size_t align, size_t n);
void* aligned_alloc(size_t align, size_t n);
int posix_memalign(void** out, size_t align, size_t n);

static long calls;
static __thread long thread_calls __attribute__((tls_model("initial-exec")));

long harness_malloc_calls(void) { return __atomic_load_n(&calls, __ATOMIC_SEQ_CST); }
long harness_malloc_thread_calls(void) { return thread_calls; }

static void count(void) {
  __atomic_add_fetch(&calls, 1, __ATOMIC_SEQ_CST);
  thread_calls++;
}

void* malloc(size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(size_t n, size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t n) {
  count();
  return __libc_realloc(p, n);
}
void free(void* p) {
  if (p) count();
  __libc_free(p);
}
void* memalign(size_t align, size_t n) {
  count();
  return __libc_memalign(align, n);
}
void* aligned_alloc(size_t align, size_t n) {
  count();
  return __libc_memalign(align, n);
}
int posix_memalign(void** out, size_t align, size_t n) {
  count();
  *out = __libc_memalign(align, n);
  return *out ? 0 : 12; /* ENOMEM */
}

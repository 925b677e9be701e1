/* gen_malloc_count.c: a counting allocator interposer, loaded with LD_PRELOAD.
 *
 * Every malloc-family call is counted and forwarded to glibc's __libc_* functions; a
 * program reads the count with gen_malloc_calls() (a weak symbol it declares). LD_PRELOAD
 * sees the calls made inside shared libraries too, which -Wl,--wrap would miss.
 */
#include <stddef.h>

extern void* __libc_malloc(size_t n);
extern void* __libc_calloc(size_t n, size_t size);
extern void* __libc_realloc(void* p, size_t n);
extern void* __libc_memalign(size_t align, size_t n);
extern void __libc_free(void* p);

static long calls;

long gen_malloc_calls(void) { return __atomic_load_n(&calls, __ATOMIC_SEQ_CST); }

static void count(void) { __atomic_add_fetch(&calls, 1, __ATOMIC_SEQ_CST); }

void* malloc(size_t n) { count(); return __libc_malloc(n); }
void* calloc(size_t n, size_t size) { count(); return __libc_calloc(n, size); }
void* realloc(void* p, size_t n) { count(); return __libc_realloc(p, n); }
void free(void* p) { if (p) count(); __libc_free(p); }
void* memalign(size_t align, size_t n) { count(); return __libc_memalign(align, n); }
void* aligned_alloc(size_t align, size_t n) { count(); return __libc_memalign(align, n); }
int posix_memalign(void** out, size_t align, size_t n) {
  count();
  *out = __libc_memalign(align, n);
  return *out ? 0 : 12; /* ENOMEM */
}

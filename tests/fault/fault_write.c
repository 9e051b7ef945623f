/*
 * fault_write.c - an LD_PRELOAD library that simulates a disk filling up,
 * for the tests of failed writes (tests/test_bad_input.c).
 *
 * SP_FAULT_WRITE_BUDGET=N: the process may write N bytes in all to regular
 * files; the write that would go past it writes what is left and the next
 * ones fail with ENOSPC, as on a full disk.  Writes to pipes, terminals and
 * other non-regular files are not counted.  write, pwrite (and their 64-bit
 * names) and writev are intercepted.  This file is part of the tests only:
 * the library and the program read no environment variables.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <unistd.h>

static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
static int configured;
static int64_t budget = -1; /* -1: unlimited */

static void configure(void)
{
    if (configured)
        return;
    const char *s = getenv("SP_FAULT_WRITE_BUDGET");
    budget = s && *s ? strtoll(s, NULL, 10) : -1;
    configured = 1;
}

/* How many of n bytes may go to fd: n, fewer, or -1 (ENOSPC). */
static ssize_t allow(int fd, size_t n)
{
    struct stat st;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))
        return (ssize_t)n;
    pthread_mutex_lock(&lock);
    configure();
    ssize_t r = (ssize_t)n;
    if (budget >= 0) {
        if (budget == 0 && n > 0)
            r = -1;
        else if ((int64_t)n > budget)
            r = (ssize_t)budget;
        if (r > 0)
            budget -= r;
    }
    pthread_mutex_unlock(&lock);
    return r;
}

typedef ssize_t (*write_fn)(int, const void *, size_t);
typedef ssize_t (*pwrite_fn)(int, const void *, size_t, off_t);
typedef ssize_t (*writev_fn)(int, const struct iovec *, int);

ssize_t write(int fd, const void *buf, size_t n)
{
    static write_fn real;
    if (!real)
        real = (write_fn)dlsym(RTLD_NEXT, "write");
    ssize_t k = allow(fd, n);
    if (k < 0) {
        errno = ENOSPC;
        return -1;
    }
    return real(fd, buf, (size_t)k);
}

static ssize_t do_pwrite(const char *name, int fd, const void *buf, size_t n, off_t off)
{
    pwrite_fn real = (pwrite_fn)dlsym(RTLD_NEXT, name);
    ssize_t k = allow(fd, n);
    if (k < 0) {
        errno = ENOSPC;
        return -1;
    }
    return real(fd, buf, (size_t)k, off);
}

ssize_t pwrite(int fd, const void *buf, size_t n, off_t off)
{
    return do_pwrite("pwrite", fd, buf, n, off);
}

ssize_t pwrite64(int fd, const void *buf, size_t n, off_t off)
{
    return do_pwrite("pwrite64", fd, buf, n, off);
}

ssize_t writev(int fd, const struct iovec *iov, int cnt)
{
    static writev_fn real;
    if (!real)
        real = (writev_fn)dlsym(RTLD_NEXT, "writev");
    size_t n = 0;
    for (int i = 0; i < cnt; i++)
        n += iov[i].iov_len;
    ssize_t k = allow(fd, n);
    if (k < 0) {
        errno = ENOSPC;
        return -1;
    }
    if ((size_t)k == n)
        return real(fd, iov, cnt);
    /* a short write: the first k bytes */
    write_fn w = (write_fn)dlsym(RTLD_NEXT, "write");
    size_t done = 0;
    for (int i = 0; i < cnt && done < (size_t)k; i++) {
        size_t part = iov[i].iov_len < (size_t)k - done ? iov[i].iov_len : (size_t)k - done;
        ssize_t r = w(fd, iov[i].iov_base, part);
        if (r < 0)
            return done ? (ssize_t)done : -1;
        done += (size_t)r;
        if ((size_t)r < part)
            break;
    }
    return (ssize_t)done;
}

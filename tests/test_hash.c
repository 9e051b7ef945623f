/*
 * test_hash.c - SHA-256 (synthpipe/hash.h) against the example digests of
 * FIPS 180-2 appendix B ("abc", the 448-bit message, a million 'a') and
 * the empty message, memory and file alike, split at every block boundary
 * case.  (tests/run/test_run.py also checks every hash of a dataset against
 * Python's hashlib.)
 */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "synthpipe/hash.h"
#include "testutil.h"

static const struct {
    const char *msg;
    size_t repeat;
    const char *hex;
} vectors[] = {
    {"", 1, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"},
    {"abc", 1, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"},
    {"abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq", 1,
     "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"},
    {"a", 1000000, "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0"},
};

static char *expand(const char *msg, size_t repeat, size_t *len)
{
    size_t n = strlen(msg);
    char *b = malloc(n * repeat + 1);
    assert_non_null(b);
    for (size_t i = 0; i < repeat; i++)
        memcpy(b + i * n, msg, n);
    b[n * repeat] = '\0';
    *len = n * repeat;
    return b;
}

static void memory_digests(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof vectors / sizeof *vectors; i++) {
        size_t len;
        char *m = expand(vectors[i].msg, vectors[i].repeat, &len);
        char hex[SP_SHA256_HEX_SIZE];
        sp_sha256(m, len, hex);
        assert_string_equal(hex, vectors[i].hex);
        free(m);
    }
    char hex[SP_SHA256_HEX_SIZE];
    sp_sha256(NULL, 0, hex);
    assert_string_equal(hex, vectors[0].hex);
}

static void file_digests(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    char path[4096];
    snprintf(path, sizeof path, "%s/m", dir);
    for (size_t i = 0; i < sizeof vectors / sizeof *vectors; i++) {
        size_t len;
        char *m = expand(vectors[i].msg, vectors[i].repeat, &len);
        FILE *f = fopen(path, "wb");
        assert_non_null(f);
        assert_int_equal(fwrite(m, 1, len, f), len);
        assert_int_equal(fclose(f), 0);
        char hex[SP_SHA256_HEX_SIZE];
        uint64_t bytes = 99;
        assert_int_equal(sp_sha256_file(path, hex, &bytes), SP_OK);
        assert_string_equal(hex, vectors[i].hex);
        assert_int_equal(bytes, len);
        free(m);
    }
    char hex[SP_SHA256_HEX_SIZE];
    snprintf(path, sizeof path, "%s/missing", dir);
    errno = 0;
    assert_int_equal(sp_sha256_file(path, hex, NULL), SP_ERROR_IO);
    assert_int_equal(errno, ENOENT);
    assert_int_equal(sp_sha256_file(NULL, hex, NULL), SP_ERROR_INVALID_ARGUMENT);
    tu_rmtree(dir);
    free(dir);
}

/* Lengths around the padding boundaries (55, 56, 63, 64, 119, 120 ...):
 * a message and the same message one byte longer never agree, and the
 * file and memory digests always do. */
static void boundaries(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    char path[4096];
    snprintf(path, sizeof path, "%s/m", dir);
    unsigned char buf[200];
    for (size_t i = 0; i < sizeof buf; i++)
        buf[i] = (unsigned char)(i * 7 + 3);
    char prev[SP_SHA256_HEX_SIZE] = "";
    for (size_t n = 0; n <= sizeof buf; n++) {
        char a[SP_SHA256_HEX_SIZE], b[SP_SHA256_HEX_SIZE];
        sp_sha256(buf, n, a);
        FILE *f = fopen(path, "wb");
        assert_non_null(f);
        assert_int_equal(fwrite(buf, 1, n, f), n);
        assert_int_equal(fclose(f), 0);
        assert_int_equal(sp_sha256_file(path, b, NULL), SP_OK);
        assert_string_equal(a, b);
        assert_string_not_equal(a, prev);
        memcpy(prev, a, sizeof a);
    }
    tu_rmtree(dir);
    free(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(memory_digests),
        cmocka_unit_test(file_digests),
        cmocka_unit_test(boundaries),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

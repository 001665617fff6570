/*
 * file.c - whole-file reads (with a size limit and clear errors for missing
 * files and directories) and atomic writes (temporary file + rename(2), which
 * POSIX guarantees replaces the target in one step).
 */
#define _POSIX_C_SOURCE 200809L

#include "io/file.h"

#include "core/internal.h"

#include <errno.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define PH_READ_CHUNK ((size_t)1 << 20) /* growth step when the size is unknown (pipes) */

ph_status ph__file_read_all(const char *path, const ph_allocator *alloc, size_t limit,
                            char **data, size_t *size, ph_error *err)
{
    *data = NULL;
    *size = 0;
    if (!path)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "no file name given");
    FILE *f = fopen(path, "rb");
    if (!f) {
        return ph__error_at(err, PH_ERROR_IO, path, 0, 0, PH__NO_OFFSET,
                           "cannot open: %s", strerror(errno));
    }
    struct stat st;
    if (fstat(fileno(f), &st) == 0 && S_ISDIR(st.st_mode)) {
        fclose(f);
        return ph__error_at(err, PH_ERROR_IO, path, 0, 0, PH__NO_OFFSET,
                           "is a directory, not a file");
    }
    size_t cap = 0, len = 0;
    if (fstat(fileno(f), &st) == 0 && S_ISREG(st.st_mode) && st.st_size >= 0) {
        if ((uintmax_t)st.st_size >= (uintmax_t)SIZE_MAX) {
            fclose(f);
            return ph__error_at(err, PH_ERROR_LIMIT, path, 0, 0, PH__NO_OFFSET,
                                "file is too large for the address space");
        }
        cap = (size_t)st.st_size + 1;
    }
    if (cap == 0)
        cap = PH_READ_CHUNK;
    if (limit && cap > limit + 1) {
        fclose(f);
        return ph__error_at(err, PH_ERROR_LIMIT, path, 0, 0, PH__NO_OFFSET,
                           "file is larger than the limit of %zu bytes",
                             limit);
    }
    char *buf = ph__alloc(alloc, cap);
    if (!buf) {
        fclose(f);
        return ph__error_at(err, PH_ERROR_OUT_OF_MEMORY, path, 0, 0, PH__NO_OFFSET,
                           "out of memory reading %zu bytes", cap);
    }
    for (;;) {
        if (len + 1 >= cap) {
            size_t ncap;
            if (!ph__add_size(cap, cap < PH_READ_CHUNK ? PH_READ_CHUNK : cap, &ncap) ||
                (limit && ncap > limit + 1 + PH_READ_CHUNK)) {
                ph__free(alloc, buf, cap);
                fclose(f);
                return ph__error_at(err, PH_ERROR_LIMIT, path, 0, 0, PH__NO_OFFSET,
                                   "file is larger than the limit of %zu bytes",
                                     limit);
            }
            char *nb = ph__realloc(alloc, buf, cap, ncap);
            if (!nb) {
                ph__free(alloc, buf, cap);
                fclose(f);
                return ph__error_at(err, PH_ERROR_OUT_OF_MEMORY, path, 0, 0, PH__NO_OFFSET,
                                   "out of memory reading the file");
            }
            buf = nb;
            cap = ncap;
        }
        size_t got = fread(buf + len, 1, cap - 1 - len, f);
        len += got;
        if (got == 0) {
            if (ferror(f)) {
                int e = errno;
                ph__free(alloc, buf, cap);
                fclose(f);
                return ph__error_at(err, PH_ERROR_IO, path, 0, 0, PH__NO_OFFSET,
                                   "read error: %s", strerror(e));
            }
            break;
        }
        if (limit && len > limit) {
            ph__free(alloc, buf, cap);
            fclose(f);
            return ph__error_at(err, PH_ERROR_LIMIT, path, 0, 0, PH__NO_OFFSET,
                               "file is larger than the limit of %zu bytes",
                                 limit);
        }
    }
    fclose(f);
    if (cap != len + 1) {
        /* The caller frees size + 1 bytes: the block must be exactly that large. */
        char *nb = ph__realloc(alloc, buf, cap, len + 1);
        if (!nb) {
            ph__free(alloc, buf, cap);
            return ph__error_at(err, PH_ERROR_OUT_OF_MEMORY, path, 0, 0, PH__NO_OFFSET,
                                "out of memory reading the file");
        }
        buf = nb;
    }
    buf[len] = '\0';
    *data = buf;
    *size = len;
    return PH_OK;
}

ph_status ph__atomic_open(ph_atomic_file *af, const char *path, ph_error *err)
{
    memset(af, 0, sizeof *af);
    if (!path || !*path)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "no output file name given");
    size_t len = strlen(path);
    if (len + 16 > sizeof af->tmp_path) {
        return ph__error_at(err, PH_ERROR_INVALID_ARGUMENT, path, 0, 0, PH__NO_OFFSET,
                           "output path is too long");
    }
    struct stat st;
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) {
        return ph__error_at(err, PH_ERROR_IO, path, 0, 0, PH__NO_OFFSET,
                           "is a directory, not a file");
    }
    memcpy(af->path, path, len + 1);
    memcpy(af->tmp_path, path, len);
    memcpy(af->tmp_path + len, ".tmpXXXXXX", 11);
    int fd = mkstemp(af->tmp_path);
    if (fd < 0) {
        return ph__error_at(err, PH_ERROR_IO, path, 0, 0, PH__NO_OFFSET,
                           "cannot create: %s", strerror(errno));
    }
    af->f = fdopen(fd, "wb");
    if (!af->f) {
        int e = errno;
        close(fd);
        unlink(af->tmp_path);
        return ph__error_at(err, PH_ERROR_IO, path, 0, 0, PH__NO_OFFSET,
                           "cannot create: %s", strerror(e));
    }
    return PH_OK;
}

ph_status ph__atomic_commit(ph_atomic_file *af, ph_error *err)
{
    int bad = ferror(af->f);
    int e = errno;
    if (fclose(af->f) != 0 && !bad) {
        bad = 1;
        e = errno;
    }
    af->f = NULL;
    /* mkstemp creates 0600; give the file the usual permissions. */
    mode_t mask = umask(0);
    umask(mask);
    if (!bad && chmod(af->tmp_path, 0666 & ~mask) != 0) {
        bad = 1;
        e = errno;
    }
    if (!bad && rename(af->tmp_path, af->path) != 0) {
        bad = 1;
        e = errno;
    }
    if (bad) {
        unlink(af->tmp_path);
        return ph__error_at(err, PH_ERROR_IO, af->path, 0, 0, PH__NO_OFFSET,
                           "write failed: %s", strerror(e));
    }
    return PH_OK;
}

void ph__atomic_abort(ph_atomic_file *af)
{
    if (af->f) {
        fclose(af->f);
        af->f = NULL;
    }
    if (af->tmp_path[0])
        unlink(af->tmp_path);
}

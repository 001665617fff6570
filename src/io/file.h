/*
 * io/file.h - whole-file reads and atomic writes, shared by every reader and
 * writer in polyhit (meshes, rays, hits, images).
 */
#ifndef PH_IO_FILE_H
#define PH_IO_FILE_H

#include "polyhit/core.h"

#include <stdio.h>

/* Reads the whole file into memory allocated with `alloc` (NULL: malloc); the
 * buffer has one extra NUL byte after *size bytes so text parsers may stop on
 * it; the block is exactly *size + 1 bytes, so free it with
 * ph__free(alloc, *data, *size + 1). A missing file, a directory, a read error
 * or a file larger than `limit` bytes (0: no limit but the address space) is an
 * error that names the path. */
ph_status ph__file_read_all(const char *path, const ph_allocator *alloc, size_t limit,
                            char **data, size_t *size, ph_error *err);

/* An output file written under a temporary name and renamed into place on
 * commit, so that readers never see a partial file. */
typedef struct ph_atomic_file {
    FILE *f;             /* write to this */
    char  tmp_path[4096];
    char  path[4096];
} ph_atomic_file;

/* Creates "<path>.tmpXXXXXX" next to path. */
ph_status ph__atomic_open(ph_atomic_file *af, const char *path, ph_error *err);
/* Flushes, closes and renames; on any failure removes the temporary file. */
ph_status ph__atomic_commit(ph_atomic_file *af, ph_error *err);
/* Closes and removes the temporary file (after a failed write). */
void ph__atomic_abort(ph_atomic_file *af);

#endif /* PH_IO_FILE_H */

/*
 * prt/prt_output.h - writing outputs: the output rule, output sets, streamed files
 *
 * Part of the C API: include prt.h, which includes every part in order.
 */
#ifndef PRT_OUTPUT_H
#define PRT_OUTPUT_H

#include "prt/prt_context.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------------------------------
 * Writing outputs (docs/reliability.md section 10)
 *
 * Every call here that writes a file (prt_light_write, prt_transport_write,
 * prt_transport_write_homework) follows one rule. A regular file, or a path that does not exist
 * yet, is replaced atomically: the bytes go to a temporary file beside it (NAME.prt-tmp.PID.N),
 * which is synced and renamed onto it, so readers see the old file or the new one. Symbolic links
 * are followed: the link's final target is replaced and the link stays. This process's own
 * descriptors (/dev/stdout, /dev/stderr, /dev/fd/N, /proc/self/fd/N) are written to directly,
 * and so is anything else that is not a regular file (a character device such as /dev/null, a
 * FIFO). Every write, sync and close is checked (PRT_ERROR_IO naming the path: a full disk,
 * /dev/full). On failure a replaced file is left as it was and the temporary is removed; writers
 * also remove the temporaries of processes that no longer exist from the folder they write in.
 * ------------------------------------------------------------------------------------- */

/* A set of files that replace their old versions together (a bake's light.txt, transport.txt
 * and transport.prtt): write each to the path prt_output_set_stage gives, then commit. */
typedef struct prt_output_set prt_output_set;

/* Prepares the output folder `dir`: creates it when its parent exists (one level, as mkdir),
 * then checks that files can be created and renamed in it, so that a folder that cannot take
 * the outputs fails now, before any work (PRT_ERROR_IO naming the folder and the reason). ctx
 * may be NULL (the calling thread then keeps the message). */
PRT_API prt_status prt_output_set_create(prt_context* ctx, const char* dir, prt_output_set** out);

/* The temporary path to write output `name` (a file name in the folder, no '/') to, owned by the
 * set. At most 64 names. */
PRT_API prt_status prt_output_set_stage(prt_output_set* set, const char* name, const char** path);

/* Moves every staged file onto its name, under an advisory lock on the folder (flock on the
 * folder itself) so that concurrent commits into one folder serialise: the folder then holds the
 * whole set of one run. SIGINT, SIGTERM and SIGHUP are held back until the moves are done. If a
 * move fails, the files this commit already replaced are put back (from hard-link backups) and
 * PRT_ERROR_IO is returned: an existing file is replaced only together with the whole set. */
PRT_API prt_status prt_output_set_commit(prt_output_set* set);

/* Destroys a set; the staged files of a set that was not committed are removed (a failed run
 * replaces nothing). NULL is a no-op. */
PRT_API void prt_output_set_destroy(prt_output_set* set);

/* Removes every temporary file this process's writers and output sets hold at the moment.
 * Async-signal-safe: a SIGINT/SIGTERM handler calls it before _exit, so that an interrupted
 * write leaves nothing behind. (SIGKILL cannot be handled: the next write into that folder
 * removes what a dead process left.) */
PRT_API void prt_remove_temporaries(void);

/* A file written by the rule above, streamed: prt_output_write calls produce(user, stream) once,
 * which writes the bytes with prt_output_stream_write (buffered, in any pieces) and returns
 * PRT_OK, and then the file is synced and moved onto path. Any other status (or a failed
 * stream write, whose message is ctx's) leaves the old file as it was and is returned. */
typedef struct prt_output_stream prt_output_stream;
typedef prt_status (*prt_output_fn)(void* user, prt_output_stream* stream);
PRT_API prt_status prt_output_write(prt_context* ctx, const char* path, prt_output_fn produce, void* user);
PRT_API prt_status prt_output_stream_write(prt_output_stream* stream, const void* bytes, size_t size);

#ifdef __cplusplus
}
#endif

#endif /* PRT_OUTPUT_H */

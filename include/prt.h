/*
 * prt.h - Precomputed Radiance Transfer baker, C API.
 *
 * Threads: a prt_context, with the scenes made in it, may be used by one thread at a time;
 * create one context per thread for parallel work (contexts share no mutable state).
 * Transports are plain data once baked. Functions that take no context (prt_sh_eval,
 * prt_sh_rotate, prt_version, ...) are reentrant.
 *
 * Conventions (SH basis, index k = l(l+1)+m, cube-map layouts, lat-long mapping, pixel
 * decoding): docs/conventions.md. "Order" L is the highest SH band, as in the GAMES202
 * homework: order L has (L+1)^2 coefficients (Direct3D's "order" is L+1).
 *
 * Every call that can fail returns a prt_status; on failure the context (or, where there is
 * no context, the calling thread) keeps a message with the detail: the OpenCL call and its
 * code, the kernel build log, the file and pixel of a bad input. Read it with
 * prt_last_error(). Descriptor structs start with `size_t size` (set it to sizeof the struct);
 * every other field zero means its default, so `prt_context_desc d = { sizeof d };` is valid.
 *
 * Descriptor sizes: new fields are only ever appended to a struct, so a caller compiled against
 * an older prt.h passes its own, smaller sizeof and still works. Any `size` from sizeof(size_t)
 * up to this header's sizeof that ends on a field boundary (the start or end of a field, or the
 * struct's sizeof) is accepted: the library reads min(size, sizeof) bytes into a zeroed struct,
 * so the fields the caller lacks have their defaults; into out-structs (prt_device_info,
 * prt_scene_data, prt_transport_info, prt_homework_scene) it writes only the fields within
 * `size` and never past `size` bytes. A size below sizeof(size_t), one that cuts a field, or
 * one above this header's sizeof (a caller newer than the library) is
 * PRT_ERROR_INVALID_ARGUMENT naming the struct.
 *
 * Versions: prt_version() and PRT_VERSION_* are CMake's project(VERSION), the one place of the
 * version. "Appended in 0.3" marks what 0.3.0 added to a struct; "appended after 0.3.0" what this
 * tree adds since, which the next release (0.4.0) ships.
 *
 * The homework's files and bake (prt.xml, transport.txt, prt_homework_bake and its jobs) are
 * prt_homework.h's, a client of this header: include it for them (this header does not).
 */
#ifndef PRT_H
#define PRT_H

/* One header per object, as Embree's rtcore.h over rtcore_*.h; each includes what it needs. */
#include "prt/prt_common.h"
#include "prt/prt_context.h"
#include "prt/prt_sh.h"
#include "prt/prt_light.h"
#include "prt/prt_scene.h"
#include "prt/prt_bake.h"
#include "prt/prt_transport.h"
#include "prt/prt_output.h"

#endif /* PRT_H */

/* SPDX-License-Identifier: Apache-2.0 */
/*
 * pnt_render.h — the C-callable entry points of pnt-render's library, for
 * fuzzing and other tools. The renderer itself is C++ (adapters/render/src).
 */
#ifndef PNT_RENDER_H
#define PNT_RENDER_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Parses (and validates) a scene in pnt-render's pbrt-v4 subset from a
 * memory buffer of `size` bytes (need not be NUL-terminated). Include and
 * Import are rejected (no file access). Returns 0 when the scene is
 * renderable, 1 otherwise with "file:line: message" copied into err
 * (err may be NULL). Never crashes or aborts on any input. */
int pnt_render_parse_scene(const char *data, size_t size, char *err, size_t err_size);

/* As pnt_render_parse_scene, but Include/Import are allowed, confined to
 * files below `dir` (no absolute paths, no ".."), each at most 1 MiB and 4 MiB
 * in all: for fuzzing the Include path inside a scratch directory. */
int pnt_render_parse_scene_in_dir(const char *data, size_t size, const char *dir, char *err,
                                  size_t err_size);

#ifdef __cplusplus
}
#endif

#endif /* PNT_RENDER_H */

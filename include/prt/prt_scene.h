/*
 * prt/prt_scene.h - scenes: meshes traced by Embree
 *
 * Part of the C API: include prt.h, which includes every part in order.
 */
#ifndef PRT_SCENE_H
#define PRT_SCENE_H

#include "prt/prt_context.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------------------------------
 * Scenes: meshes traced by Embree
 * ------------------------------------------------------------------------------------- */

typedef struct prt_scene prt_scene;

/* Creates an empty scene in ctx. The scene must be destroyed before its context. */
PRT_API prt_status prt_scene_create(prt_context* ctx, prt_scene** out);

/* Destroys a scene. NULL is a no-op. */
PRT_API void prt_scene_destroy(prt_scene* scene);

/* A triangle mesh in caller memory (copied by prt_scene_add_mesh). Strides are in bytes,
 * multiples of 4 and at least 12; 0 means packed (3 floats). */
typedef struct prt_mesh_desc {
  size_t size;
  const float* positions; /* vertex_count x 3, required, finite */
  size_t position_stride;
  const float* normals;   /* vertex_count x 3, non-zero (renormalised unless unit within
                             1e-6); NULL: area-weighted from the triangles */
  size_t normal_stride;
  const float* albedo;    /* vertex_count x 3 linear RGB in [0, 1]; NULL: the bake's albedo */
  size_t albedo_stride;
  size_t vertex_count;
  const uint32_t* indices; /* triangle_count x 3, each < vertex_count */
  size_t triangle_count;
  /* Appended after 0.3.0 (an older caller's smaller size leaves them 0): */
  const float* uv;         /* vertex_count x 2 texture coordinates (u, v), v up (OBJ's; glTF's
                              v is 1 - this), finite: UV set 0 of a texel bake; NULL: none */
  size_t uv_stride;        /* bytes, a multiple of 4, at least 8; 0 = packed (2 floats) */
} prt_mesh_desc;

/* Adds a mesh; its vertices follow those of earlier meshes (*first_vertex, may be NULL, gets
 * the index of its first one). Meshes occlude each other. A triangle is degenerate when two of
 * its indices are equal or its area is <= 1e-12 d^2, d the diagonal of the bounding box of the
 * vertices the triangles use; the rule is the same for mesh files (prt_scene_load_mesh).
 * Degenerate triangles are kept in the corners (prt_scene_data) but never traced, with a scene
 * warning; a mesh with no other triangle is PRT_ERROR_BAD_INPUT. */
PRT_API prt_status prt_scene_add_mesh(prt_scene* scene, const prt_mesh_desc* mesh,
                                      uint32_t* first_vertex);

/* Loads a mesh file (.obj .ply .off .stl .gltf .glb; docs/conventions.md section 5 has the vertex
 * identity rule and the vertex order) and adds it as prt_scene_add_mesh does. The file's
 * vertices come first, in file order: file vertex i is vertex *first_vertex + i, always
 * (vertices on no face included; two file vertices are never merged, even when identical);
 * vertices split off a file vertex (a second normal or albedo) follow, in order of first use in
 * the faces. The files it names are read only inside its own folder (prt_mesh_load_desc). */
PRT_API prt_status prt_scene_load_mesh(prt_scene* scene, const char* path, uint32_t* first_vertex);

/* Options of prt_scene_load_mesh_with. */
typedef struct prt_mesh_load_desc {
  size_t size;
  /* The folder the files a mesh file names (a glTF's buffer and image URIs, an OBJ's mtllib)
   * must resolve inside, after percent-decoding and normalising, through symlinks (absolute
   * paths and schemes other than data: are refused everywhere; docs/reliability.md section 11).
   * NULL or "": the mesh file's own folder. A wider folder is for trusted pipelines; it must
   * exist (else PRT_ERROR_IO). A reference outside is PRT_ERROR_BAD_INPUT naming its URI. */
  const char* asset_root;
} prt_mesh_load_desc;

/* prt_scene_load_mesh with options; desc may be NULL (the defaults: prt_scene_load_mesh). */
PRT_API prt_status prt_scene_load_mesh_with(prt_scene* scene, const char* path, const prt_mesh_load_desc* desc,
                                            uint32_t* first_vertex);

/* Builds the Embree BVH. Call after the last mesh and before baking. */
PRT_API prt_status prt_scene_commit(prt_scene* scene);

/* The number of vertices over all meshes: the rows of a bake. */
PRT_API prt_status prt_scene_vertex_count(const prt_scene* scene, size_t* count);

/* A read-only view of a scene's flattened data, owned by the scene (valid until it is
 * destroyed or a mesh is added): what a renderer needs to draw a bake. */
typedef struct prt_scene_data {
  size_t size;
  size_t vertex_count;
  const float* positions;     /* vertex_count x 3 */
  const float* normals;       /* vertex_count x 3, unit */
  const float* albedo;        /* vertex_count x 3; 0 where has_albedo is 0 */
  const uint8_t* has_albedo;  /* vertex_count: 1 where the mesh gave the vertex an albedo */
  size_t triangle_count;      /* the traced (non-degenerate) triangles */
  const uint32_t* triangles;  /* triangle_count x 3 */
  size_t corner_triangle_count; /* every triangle as given or as in the files, in order */
  const uint32_t* corners;    /* corner_triangle_count x 3 (transport.txt's corner order) */
  /* Appended after 0.3.0: */
  const float* corner_uv0;    /* corner_triangle_count x 3 x 2: each corner's UV set 0 (v up),
                                 NaN for a corner without; NULL when no mesh has set 0 */
  const float* corner_uv1;    /* the same for UV set 1 (glTF TEXCOORD_1) */
} prt_scene_data;

PRT_API prt_status prt_scene_get_data(const prt_scene* scene, prt_scene_data* out);

/* What loading or adding meshes dropped or repaired without failing, in order, each starting
 * with the file path (or "prt_mesh_desc"): a material library not found ("no albedo"), faces
 * without a material colour, degenerate triangles not traced, vertices on no face, normals
 * computed where the file had bad ones. Not errors: the bake goes on; a tool should show them.
 * prt_scene_warning's *message is owned by the scene, valid until it is destroyed or a mesh is
 * added; index >= the count is PRT_ERROR_INVALID_ARGUMENT. */
PRT_API prt_status prt_scene_warning_count(const prt_scene* scene, size_t* count);
PRT_API prt_status prt_scene_warning(const prt_scene* scene, size_t index, const char** message);

#ifdef __cplusplus
}
#endif

#endif /* PRT_SCENE_H */

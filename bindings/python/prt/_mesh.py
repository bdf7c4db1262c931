"""Meshes as prt_mesh_desc reads them, and trimesh's as those: (n, 3) float32 rows with their
stride (`_rows`), (m, 3) uint32 triangles, albedo rows, and the trimesh adapters behind
Scene.add_trimesh: colours to linear float (code / 255, as lib/mesh reads 8-bit vertex colours),
face colours split into one vertex per (vertex, colour) with area-weighted normals, and the
arrays of one trimesh geometry.
"""
import warnings

import numpy as np

from ._ffi import _real

def _rows(a, name, rows=None):
    """An (n, 3) float32 array the C API can read with a row stride: returned as it is when its
    dtype is native float32 and each row's 3 floats are packed (any positive row stride), else
    converted to a packed copy. Returns (array, byte stride)."""
    arr = _real(a, name)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError("%s must have shape (n, 3), got %s" % (name, arr.shape))
    if rows is not None and arr.shape[0] != rows:
        raise ValueError("%s has %d rows but positions has %d" % (name, arr.shape[0], rows))
    f4 = np.dtype(np.float32)
    if not (arr.dtype == f4 and arr.flags.aligned and arr.strides[1] == 4 and arr.strides[0] >= 12):
        arr = np.ascontiguousarray(arr, dtype=f4)
    return arr, (0 if arr.flags.c_contiguous else arr.strides[0])


def _triangles(a):
    """An (m, 3) C-contiguous uint32 index array, converted (range-checked) when needed."""
    arr = np.asarray(a)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError("indices must have shape (m, 3), got %s" % (arr.shape,))
    if arr.dtype.kind not in "iu":
        raise TypeError("indices must be integers, not %s" % arr.dtype)
    u4 = np.dtype(np.uint32)
    if arr.dtype != u4:
        if arr.size and (arr.min() < 0 or arr.max() > 0xFFFFFFFF):
            raise ValueError("indices must be in [0, 2^32)")
        arr = arr.astype(u4)
    return np.ascontiguousarray(arr)


def _albedo_rows(albedo, n):
    """A grey value or (r, g, b) broadcast to (n, 3); (n, 3) rows as they are."""
    arr = _real(albedo, "albedo")
    if arr.ndim == 0 or arr.shape == (3,):
        return np.broadcast_to(arr.astype(np.float32), (n, 3))
    if arr.ndim == 1:
        raise ValueError("albedo must be a grey value, (r, g, b) or (n, 3) rows, got shape %s" % (arr.shape,))
    return arr


def _colour_rows(c, what):
    """trimesh colours (uint8 RGBA rows, or one row) -> linear float32 RGB: code / 255 in float,
    as lib/mesh/mesh.cpp divides 8-bit vertex colours. Float colours are taken as they are."""
    arr = np.asarray(c)
    if arr.dtype == np.uint8:
        return arr[..., :3].astype(np.float32) / np.float32(255)
    if arr.dtype.kind == "f":
        return arr[..., :3].astype(np.float32)
    raise TypeError("%s has dtype %s; expected uint8 or float colours" % (what, arr.dtype.name))


def _area_weighted_normals(positions, faces):
    """Per-vertex sum of the adjacent triangles' (double) cross products, normalised; (0, 0, 1)
    for a vertex without area (prt's rule for computed normals)."""
    p = positions.astype(np.float64)
    cross = np.cross(p[faces[:, 1]] - p[faces[:, 0]], p[faces[:, 2]] - p[faces[:, 0]])
    acc = np.zeros_like(p)
    for k in range(3):
        np.add.at(acc, faces[:, k], cross)
    length = np.linalg.norm(acc, axis=1, keepdims=True)
    out = np.tile([0.0, 0.0, 1.0], (len(p), 1))
    np.divide(acc, length, out=out, where=length > 0)
    return out


def _trimesh_parts(mesh):
    """(geometry, 4x4 transform or None) for a trimesh.Trimesh, or for every geometry instance
    of a trimesh.Scene (its graph's nodes_geometry, in order). The transforms are applied by
    _trimesh_arrays, not by Scene.dump(), which copies each geometry: a copy of a textured
    material needs PIL, and other trimesh calls scipy, neither of which this needs."""
    if hasattr(mesh, "vertices") and hasattr(mesh, "faces"):
        return [(mesh, None)]
    if hasattr(mesh, "graph") and hasattr(mesh, "geometry"):
        parts = []
        for node in mesh.graph.nodes_geometry:
            transform, name = mesh.graph[node]
            geometry = mesh.geometry[name]
            if hasattr(geometry, "faces"):  # a Trimesh (paths and point clouds have no triangles)
                parts.append((geometry, np.asarray(transform, np.float64)))
        return parts
    if hasattr(mesh, "dump"):  # a scene-like object without a graph: its geometries, placed
        return [(part, None) for part in mesh.dump()]
    raise TypeError("expected a trimesh.Trimesh or trimesh.Scene, not %r" % type(mesh).__name__)


def _transformed(positions, faces, nrm, transform):
    """A scene node's transform applied as trimesh's apply_transform does it (transform_points;
    normals by the adjugate, renormalised; the winding reversed by a reflection)."""
    if transform is None or np.allclose(transform, np.eye(4), atol=1e-8):
        return positions, faces, nrm
    from trimesh import transformations  # numpy only
    positions = transformations.transform_points(positions, matrix=transform)
    linear = transform[:3, :3]
    if not np.allclose(linear, np.eye(3), atol=1e-6):
        flip = transformations.flips_winding(transform)
        if nrm is not None:
            adjugate = np.cross(linear.T[[1, 2, 0]], linear.T[[2, 0, 1]]) * (-1 if flip else 1)
            nrm = nrm @ adjugate
            length = np.linalg.norm(nrm, axis=1, keepdims=True)
            nrm = np.divide(nrm, length, out=np.zeros_like(nrm), where=length > 0)
        if flip:
            faces = np.ascontiguousarray(np.fliplr(faces))
    return positions, faces, nrm


def _trimesh_uv(part):
    """A TextureVisuals' (n, 2) uv, one per vertex (UV set 0), or None."""
    visual = getattr(part, "visual", None)
    uv = getattr(visual, "uv", None) if getattr(visual, "kind", None) == "texture" else None
    if uv is None:
        return None
    uv = np.asarray(uv)
    return uv if uv.shape == (len(part.vertices), 2) else None


def _trimesh_arrays(part, normals, want_colours, transform=None):
    """positions, faces, normals or None, albedo or None, uv or None for one trimesh geometry
    (with its scene node's transform)."""
    positions, faces, nrm = _transformed(np.asarray(part.vertices), np.asarray(part.faces),
                                         np.asarray(part.vertex_normals) if normals else None, transform)
    uv = _trimesh_uv(part)
    visual = getattr(part, "visual", None) if want_colours else None
    kind = getattr(visual, "kind", None)
    if kind == "vertex":
        return positions, faces, nrm, _colour_rows(visual.vertex_colors, "vertex_colors"), uv
    if kind == "texture":
        material = getattr(visual, "material", None)
        colour = getattr(material, "main_color", None)
        if getattr(material, "image", None) is not None:
            warnings.warn("add_trimesh: the mesh's texture is not sampled; its material colour "
                          "is the albedo", stacklevel=3)
        return positions, faces, nrm, None if colour is None else _colour_rows(colour, "main_color"), uv
    if kind != "face":
        return positions, faces, nrm, None, uv  # no colours (kind None), or a kind we do not know
    # Face colours: one vertex per (vertex, colour) pair that a face uses.
    palette, colour_of_face = np.unique(_colour_rows(visual.face_colors, "face_colors"), axis=0,
                                        return_inverse=True)
    colour_of_face = colour_of_face.reshape(-1)
    faces = faces.astype(np.int64)
    keys, new_faces = np.unique(faces * len(palette) + colour_of_face[:, None], return_inverse=True)
    vertex, colour = keys // len(palette), keys % len(palette)
    if len(keys) == len(np.unique(faces)):  # every vertex has one colour: nothing to split
        albedo = np.ones((len(positions), 3), np.float32)  # unused vertices: any valid value
        albedo[vertex] = palette[colour]
        return positions, faces, nrm, albedo, uv
    nrm = (nrm if nrm is not None else _area_weighted_normals(positions, faces))[vertex]
    return (positions[vertex], new_faces.reshape(faces.shape), nrm, palette[colour],
            None if uv is None else uv[vertex])

#!/usr/bin/env python3
# Writes the trimesh-made glTF test files of this folder (README.md) from ../meshes/teapot_1k.obj:
#   python3 tests/data/gltf/make_trimesh.py    (trimesh from PyPI; the tests read the output)
# teapot_1k_trimesh.glb: the teapot as trimesh exports it (float POSITION/NORMAL, uint32 indices).
# teapot_1k_colors_trimesh.glb: the same with vertex colours, COLOR_0 as trimesh writes it (VEC4
# UNSIGNED_BYTE normalized); vertex i has colour ((37 i) % 256, (91 i) % 256, (53 i) % 256, 255),
# which tests/test_gltf.cpp checks.
import os

import numpy as np
import trimesh

here = os.path.dirname(os.path.abspath(__file__))
obj = os.path.join(here, "..", "meshes", "teapot_1k.obj")
# process=False keeps the OBJ's vertices and their order (no merging). trimesh 5.2.5 writes
# normals of its own, not the OBJ's vn (even when given them: its export recomputes them), so
# the tests compare positions and triangles with the OBJ, not normals.
mesh = trimesh.load(obj, process=False, force="mesh")
mesh.export(os.path.join(here, "teapot_1k_trimesh.glb"), include_normals=True)
i = np.arange(len(mesh.vertices))
colors = np.stack([(37 * i) % 256, (91 * i) % 256, (53 * i) % 256, np.full_like(i, 255)], axis=1)
coloured = trimesh.Trimesh(mesh.vertices, mesh.faces, vertex_normals=mesh.vertex_normals,
                           vertex_colors=colors.astype(np.uint8), process=False)
coloured.export(os.path.join(here, "teapot_1k_colors_trimesh.glb"), include_normals=True)
